// Spectra reduced to RGB (spectrum.h): constants and white points, two integrations of the same
// blackbody, CIE A against its Planckian, the conductor fit on flat and varying spectra, and the
// errors of bad spectrum files and parameters.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "bxdf.h"
#include "materials.h"
#include "molten/core/blackbody.h"
#include "molten/core/error.h"
#include "molten/render/scene.h"
#include "scene_data.h"
#include "scene_from_text.h"
#include "spectrum.h"

using namespace molten::render;
using molten::Rgb;
using molten::render::test::expectRgbNear;

namespace {

Spectrum constant(double v) { return Spectrum::piecewiseLinear({300, 900}, {v, v}); }

std::filesystem::path tempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("molten_spectrum_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

void writeText(const std::filesystem::path& file, const std::string& text) {
  std::filesystem::create_directories(file.parent_path());
  std::ofstream(file) << text;
}

std::string worldError(const std::string& worldText, const std::filesystem::path& dir = ".") {
  return test::loadError("Camera \"perspective\"\nWorldBegin\n" + worldText, dir);
}

}  // namespace

TEST(Spectrum, ConstantReflectanceIsGrey) {
  expectRgbNear(reflectanceRgb(constant(0.3)), Rgb(0.3f), 1e-6f);
  expectRgbNear(reflectanceRgb(constant(2.5)), Rgb(2.5f), 1e-5f);
}

TEST(Spectrum, PiecewiseLinearInterpolatesAndIsZeroOutside) {
  const Spectrum s = Spectrum::piecewiseLinear({400, 500}, {1, 3});
  EXPECT_DOUBLE_EQ(s.at(400), 1);
  EXPECT_DOUBLE_EQ(s.at(450), 2);
  EXPECT_DOUBLE_EQ(s.at(450.5), 2.01);
  EXPECT_DOUBLE_EQ(s.at(399), 0);
  EXPECT_DOUBLE_EQ(s.at(501), 0);
}

TEST(Spectrum, D65EmitsTheRec709White) {
  // The colour space's white point, reached from its spectrum through the fitted CIE functions:
  // within 1% of (1, 1, 1), the fit's own error.
  expectRgbNear(emissionRgb(*Spectrum::namedIlluminant("stdillum-D65")), Rgb(1), 0.01f);
  EXPECT_NEAR(emissionRgb(constant(7)).luminance(), 1, 1e-5);
}

TEST(Spectrum, BlackbodyEmissionMatchesTheCoreIntegration) {
  // Riemann sums at 1 nm here, Simpson's rule in molten::blackbodyRgb: the same colour.
  for (double kelvin : {2000.0, 3000.0, 6500.0, 10000.0})
    expectRgbNear(emissionRgb(Spectrum::blackbody(kelvin)),
                  molten::blackbodyRgb(kelvin, molten::BlackbodyMode::Normalized), 2e-3f);
  EXPECT_NEAR(Spectrum::blackbody(5000).at(580.0), 1, 1e-3);  // Wien's peak at 579.6 nm
}

TEST(Spectrum, IlluminantAIsItsPlanckian) {
  // CIE A is Planck's law at 2848 K with c2 = 1.435e-2 m·K, i.e. 2856 K with today's c2.
  expectRgbNear(emissionRgb(*Spectrum::namedIlluminant("stdillum-A")),
                emissionRgb(Spectrum::blackbody(2848 * 1.4387769e-2 / 1.435e-2)), 1e-4f);
  EXPECT_FALSE(Spectrum::namedIlluminant("stdillum-F1"));
}

TEST(Spectrum, ConductorFitOfFlatSpectraIsExact) {
  const ConductorRgb fit = conductorRgb(constant(0.2), constant(3.5));
  expectRgbNear(fit.eta, Rgb(0.2f), 2e-3f);
  expectRgbNear(fit.k, Rgb(3.5f), 2e-3f);
  EXPECT_LT(fit.fresnelError, 1e-4f);
}

TEST(Spectrum, ConductorFitFollowsTheSpectralFresnelCurve) {
  // A gold-like conductor: η falls from 1.6 to 0.2 and k rises from 1.8 to 5 over the visible.
  const Spectrum eta = Spectrum::piecewiseLinear({360, 500, 600, 830}, {1.6, 1.0, 0.25, 0.2});
  const Spectrum k = Spectrum::piecewiseLinear({360, 500, 600, 830}, {1.8, 1.9, 3.0, 5.0});
  const ConductorRgb fit = conductorRgb(eta, k);
  EXPECT_LT(fit.fresnelError, 0.01f);
  // At normal incidence the fit is exact: the spectral reflectance reduced as a reflectance.
  std::vector<double> lambda, f0;
  for (int nm = Spectrum::kMinNm; nm <= Spectrum::kMaxNm; ++nm) {
    lambda.push_back(nm);
    f0.push_back(frConductor(1, Rgb(float(eta.at(nm))), Rgb(float(k.at(nm)))).r);
  }
  expectRgbNear(fit.scale * frConductor(1, fit.eta, fit.k), reflectanceRgb(Spectrum::piecewiseLinear(lambda, f0)),
                1e-4f);
}

TEST(Spectrum, FilesResolveAgainstTheSceneFileAndAreInputs) {
  const auto dir = tempDir("files");
  writeText(dir / "spds" / "flat.spd", "# a flat spectrum\n300 0.25\n\n900 0.25 # end\n");
  writeText(dir / "sub" / "part.pbrt",
            "Material \"diffuse\" \"spectrum reflectance\" \"../spds/flat.spd\"\n"
            "Shape \"sphere\"\n");
  Scene scene = Scene::fromString(
      "Camera \"perspective\"\nWorldBegin\nInclude \"sub/part.pbrt\"\n"
      "Material \"diffuse\" \"spectrum reflectance\" [400 0.5 700 0.5]\nShape \"sphere\"\n"
      "LightSource \"point\" \"blackbody I\" 3000\n",
      "t.pbrt", dir);
  const auto& shapes = scene.data().shapes;
  expectRgbNear(std::get<DiffuseBxdf>(shapes[0].material->bxdf({})).R, Rgb(0.25f), 1e-5f);
  // Zero outside 400-700 nm, as pbrt-v4's piecewise-linear spectra: a little less than 0.5.
  const Rgb inline_ = std::get<DiffuseBxdf>(shapes[1].material->bxdf({})).R;
  EXPECT_GT(inline_.g, 0.49f);
  EXPECT_LT(inline_.g, 0.5f);
  const auto& inputs = scene.data().inputFiles;
  EXPECT_NE(std::find(inputs.begin(), inputs.end(), dir / "sub" / "../spds/flat.spd"), inputs.end());
  std::filesystem::remove_all(dir);
}

TEST(Spectrum, BadFilesAndListsAreErrorsNamingTheValue) {
  const auto dir = tempDir("bad");
  writeText(dir / "word.spd", "400 0.5\n500 bright\n");
  writeText(dir / "down.spd", "400 0.5\n390 0.5\n");
  writeText(dir / "odd.spd", "400 0.5\n500\n");
  const std::string material = "Material \"conductor\" \"spectrum eta\" ";
  const std::string word = (dir / "word.spd").string();
  EXPECT_EQ(worldError(material + "\"word.spd\"", dir),
            word + ":2:5: spectrum file: expected a number (got 'bright')");
  EXPECT_EQ(worldError(material + "\"down.spd\"", dir),
            (dir / "down.spd").string() +
                ":2:1: spectrum file: wavelengths must increase (previous 400.000000 nm) (got "
                "'390')");
  EXPECT_EQ(worldError(material + "\"odd.spd\"", dir),
            (dir / "odd.spd").string() +
                ":2: spectrum file: odd number of values (a wavelength without its value)");
  EXPECT_EQ(worldError(material + "\"none.spd\"", dir),
            "t.pbrt:3:22: parameter 'eta': neither a spectrum file nor a named spectrum "
            "(metal-{Ag,Al,Au,Cu,CuZn}-{eta,k}, stdillum-{A,D65}) (got 'none.spd')");
  EXPECT_EQ(worldError(material + "[400 1 500]"),
            "t.pbrt:3:22: parameter 'eta' needs a multiple of 2 values, got 3 (got 'spectrum eta')");
  EXPECT_EQ(worldError(material + "[500 1 400 1]"),
            "t.pbrt:3:22: parameter 'eta': wavelengths must increase (previous 500.000000 nm) (got "
            "'400.000000')");
  EXPECT_EQ(worldError("LightSource \"point\" \"blackbody I\" -5"),
            "t.pbrt:3:21: parameter 'I': the temperature must be > 0 K (got '-5.000000')");
  std::filesystem::remove_all(dir);
}
