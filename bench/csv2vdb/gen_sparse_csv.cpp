// Writes the csv2vdb benchmark input: every cell of a ball of a given radius (in voxels) as a
// sparse "i,j,k,value" row, in i-j-k order as exporters write them, with a smooth positive value.
// Usage: gen_sparse_csv OUT.csv RADIUS

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s OUT.csv RADIUS\n", argv[0]);
    return 1;
  }
  std::FILE* out = std::fopen(argv[1], "wb");
  if (!out) {
    std::perror(argv[1]);
    return 2;
  }
  const int r = std::atoi(argv[2]);
  std::fputs("i,j,k,value\n", out);
  char line[96];
  unsigned long long rows = 0;
  for (int i = -r; i <= r; ++i) {
    for (int j = -r; j <= r; ++j) {
      for (int k = -r; k <= r; ++k) {
        const double d2 = double(i) * i + double(j) * j + double(k) * k;
        if (d2 > double(r) * r) continue;
        const double v = 1.0 + 0.5 * std::sin(0.05 * i) * std::cos(0.07 * j) + 0.001 * k;
        const int n = std::snprintf(line, sizeof line, "%d,%d,%d,%.6g\n", i, j, k, v);
        std::fwrite(line, 1, std::size_t(n), out);
        ++rows;
      }
    }
  }
  std::fclose(out);
  std::printf("%llu\n", rows);
  return 0;
}
