#include "geometry.h"

namespace molten::render {

Transform::Matrix Transform::identity() {
  Matrix m{};
  for (int i = 0; i < 4; ++i) m[i][i] = 1;
  return m;
}

namespace {
Transform::Matrix multiply(const Transform::Matrix& a, const Transform::Matrix& b) {
  Transform::Matrix r{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) r[i][j] += a[i][k] * b[k][j];
  return r;
}

// Gauss-Jordan elimination with full pivoting; false when singular.
bool invert(const Transform::Matrix& m, Transform::Matrix* out) {
  Transform::Matrix a = m, inv{};
  for (int i = 0; i < 4; ++i) inv[i][i] = 1;
  for (int col = 0; col < 4; ++col) {
    int pivot = col;
    for (int r = col + 1; r < 4; ++r)
      if (std::fabs(a[r][col]) > std::fabs(a[pivot][col])) pivot = r;
    if (std::fabs(a[pivot][col]) < 1e-300) return false;
    std::swap(a[pivot], a[col]);
    std::swap(inv[pivot], inv[col]);
    const double s = 1 / a[col][col];
    for (int j = 0; j < 4; ++j) {
      a[col][j] *= s;
      inv[col][j] *= s;
    }
    for (int r = 0; r < 4; ++r) {
      if (r == col) continue;
      const double f = a[r][col];
      for (int j = 0; j < 4; ++j) {
        a[r][j] -= f * a[col][j];
        inv[r][j] -= f * inv[col][j];
      }
    }
  }
  *out = inv;
  return true;
}
}  // namespace

bool Transform::fromMatrix(const Matrix& m, Transform* out) {
  Matrix inv;
  if (!invert(m, &inv)) return false;
  *out = Transform(m, inv);
  return true;
}

Transform Transform::translate(const Vec3d& d) {
  Matrix m = identity(), inv = identity();
  for (int i = 0; i < 3; ++i) {
    m[i][3] = d[i];
    inv[i][3] = -d[i];
  }
  return {m, inv};
}

Transform Transform::scale(const Vec3d& s) {
  Matrix m = identity(), inv = identity();
  for (int i = 0; i < 3; ++i) {
    m[i][i] = s[i];
    inv[i][i] = 1 / s[i];
  }
  return {m, inv};
}

Transform Transform::rotate(double degrees, Vec3d axis) {
  const Matrix m = rotationMatrix(degrees, axis / std::sqrt(dot(axis, axis)));
  Matrix t = identity();  // a rotation's inverse is its transpose
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) t[i][j] = m[j][i];
  return {m, t};
}

bool Transform::lookAt(const Vec3d& pos, const Vec3d& look, const Vec3d& up, Transform* out) {
  const Vec3d d = look - pos;
  if (dot(d, d) == 0 || dot(up, up) == 0) return false;
  const Vec3d dir = d / std::sqrt(dot(d, d));
  Vec3d right = cross(up / std::sqrt(dot(up, up)), dir);
  if (dot(right, right) == 0) return false;
  right = right / std::sqrt(dot(right, right));
  const Vec3d newUp = cross(dir, right);
  Matrix worldFromCamera = identity();
  for (int i = 0; i < 3; ++i) {
    worldFromCamera[i][0] = right[i];
    worldFromCamera[i][1] = newUp[i];
    worldFromCamera[i][2] = dir[i];
    worldFromCamera[i][3] = pos[i];
  }
  Matrix cameraFromWorld;
  if (!invert(worldFromCamera, &cameraFromWorld)) return false;
  *out = Transform(cameraFromWorld, worldFromCamera);
  return true;
}

Transform Transform::operator*(const Transform& t) const {
  return {multiply(m_, t.m_), multiply(t.inv_, inv_)};
}

Vec3f Transform::point(const Vec3f& p) const {
  double r[4];
  for (int i = 0; i < 4; ++i) r[i] = m_[i][0] * p.x + m_[i][1] * p.y + m_[i][2] * p.z + m_[i][3];
  if (r[3] == 1) return {float(r[0]), float(r[1]), float(r[2])};
  return {float(r[0] / r[3]), float(r[1] / r[3]), float(r[2] / r[3])};
}

Vec3f Transform::pointError(const Vec3f& p, const Vec3f& pError) const {
  Vec3f e;
  for (int i = 0; i < 3; ++i) {
    double propagated = 0, magnitude = std::fabs(m_[i][3]);
    for (int j = 0; j < 3; ++j) {
      propagated += std::fabs(m_[i][j]) * pError[j];
      magnitude += std::fabs(m_[i][j] * p[j]);
    }
    e[i] = float((gamma(3) + 1) * propagated + gamma(3) * magnitude);
  }
  return e;
}

Vec3f Transform::vector(const Vec3f& v) const {
  return {float(m_[0][0] * v.x + m_[0][1] * v.y + m_[0][2] * v.z),
          float(m_[1][0] * v.x + m_[1][1] * v.y + m_[1][2] * v.z),
          float(m_[2][0] * v.x + m_[2][1] * v.y + m_[2][2] * v.z)};
}

Vec3f Transform::normal(const Vec3f& n) const {
  return {float(inv_[0][0] * n.x + inv_[1][0] * n.y + inv_[2][0] * n.z),
          float(inv_[0][1] * n.x + inv_[1][1] * n.y + inv_[2][1] * n.z),
          float(inv_[0][2] * n.x + inv_[1][2] * n.y + inv_[2][2] * n.z)};
}

Bounds3f Transform::bounds(const Bounds3f& b) const {
  Bounds3f out;
  if (b.empty()) return out;
  for (int corner = 0; corner < 8; ++corner)
    out.extend(point({corner & 1 ? b.hi.x : b.lo.x, corner & 2 ? b.hi.y : b.lo.y,
                      corner & 4 ? b.hi.z : b.lo.z}));
  return out;
}

bool Transform::isAffine() const {
  return m_[3][0] == 0 && m_[3][1] == 0 && m_[3][2] == 0 && m_[3][3] == 1;
}

bool Transform::swapsHandedness() const {
  const double det = m_[0][0] * (m_[1][1] * m_[2][2] - m_[1][2] * m_[2][1]) -
                     m_[0][1] * (m_[1][0] * m_[2][2] - m_[1][2] * m_[2][0]) +
                     m_[0][2] * (m_[1][0] * m_[2][1] - m_[1][1] * m_[2][0]);
  return det < 0;
}

double Transform::uniformScale() const {
  if (!isAffine()) return 0;
  Vec3d cols[3];
  for (int j = 0; j < 3; ++j) cols[j] = {m_[0][j], m_[1][j], m_[2][j]};
  const double s = std::sqrt(dot(cols[0], cols[0]));
  const double tol = 1e-6 * s * s;
  for (int i = 0; i < 3; ++i) {
    if (std::fabs(dot(cols[i], cols[i]) - s * s) > tol) return 0;
    for (int j = i + 1; j < 3; ++j)
      if (std::fabs(dot(cols[i], cols[j])) > tol) return 0;
  }
  return s;
}

}  // namespace molten::render
