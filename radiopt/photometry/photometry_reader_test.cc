// The readers against the manufacturers' files in testdata/photometry/ (flux
// from the README: Photometric Toolbox for IES, lamp flux × LOR for
// EULUMDAT) and against tiny hand-made files whose every number is known.
#include "radiopt/photometry/photometry_reader.h"

#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <sstream>
#include <string>

namespace radiopt {
namespace {

const std::string kDir = std::string(RADIOPT_TESTDATA_DIR) + "/photometry/";

// A gtest name from a file name: "RAB_2.ies" -> "RAB_2_ies".
std::string TestName(std::string file) {
  for (char& ch : file)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return file;
}

struct FluxCase {
  const char* file;
  double reference_flux_lm;
  PhotometricSymmetry symmetry;
  double input_power_w;
};

class RealFileFlux : public ::testing::TestWithParam<FluxCase> {};

TEST_P(RealFileFlux, IntegratedFluxMatchesReference) {
  const FluxCase& c = GetParam();
  StatusOr<PhotometricTable> table = ReadPhotometryFile(kDir + c.file);
  ASSERT_TRUE(table.ok()) << table.status();
  EXPECT_EQ(table->symmetry, c.symmetry) << ToString(table->symmetry);
  const double error = table->flux_lm / c.reference_flux_lm - 1.0;
  EXPECT_LE(std::abs(error), 0.005) << c.file << ": integrated " << table->flux_lm
                                    << " lm, reference " << c.reference_flux_lm << " lm";
  std::cout << "[ numbers  ] " << c.file << ": flux_lm=" << table->flux_lm
            << " reference_lm=" << c.reference_flux_lm << " relative_error=" << error << "\n";
  EXPECT_DOUBLE_EQ(table->input_power_w, c.input_power_w);
  EXPECT_FALSE(table->luminaire.empty());
}

// Flux references: testdata/photometry/README.md. EULUMDAT: lamp flux × LOR
// (both files: LOR 100 %).
INSTANTIATE_TEST_SUITE_P(
    Photometry, RealFileFlux,
    ::testing::Values(FluxCase{"RAB_2.ies", 5834.2, PhotometricSymmetry::kAboutC0C180, 55.1},
                      FluxCase{"RAB_3.ies", 13359.57, PhotometricSymmetry::kNone, 97.2},
                      FluxCase{"RAB_4.ies", 5821.76, PhotometricSymmetry::kAboutC0C180, 88.7},
                      FluxCase{"RAB_5.ies", 753.8, PhotometricSymmetry::kQuadrants, 9.39},
                      FluxCase{"RAB_7.ies", 531.98, PhotometricSymmetry::kAxial, 8.64},
                      FluxCase{"LEDVANCE_BIOLUX_HCL_PL600_4058075724549.ldt", 4400.0,
                               PhotometricSymmetry::kQuadrants, 40.0},
                      FluxCase{"DekoLight_acrux_565315.ldt", 452.85, PhotometricSymmetry::kNone,
                               6.9}),
    [](const ::testing::TestParamInfo<FluxCase>& info) { return TestName(info.param.file); });

TEST(IesReader, RealFileDetails) {
  // RAB_3: candela multiplier 1.0043784, metres, asymmetric 0-360.
  StatusOr<PhotometricTable> rab3 = ReadPhotometryFile(kDir + "RAB_3.ies");
  ASSERT_TRUE(rab3.ok()) << rab3.status();
  EXPECT_EQ(rab3->format, "IES LM-63-2002");
  EXPECT_NEAR(rab3->IntensityCd(0.0, 0.0), 4895.584 * 1.0043784, 1e-9);
  EXPECT_NEAR(rab3->luminous_width_m, 0.21, 1e-12);
  EXPECT_EQ(rab3->lamp_flux_lm, 0.0);       // -1: absolute photometry.
  EXPECT_EQ(rab3->luminaire, "ARBAY2-95");  // No [LUMCAT] or [LUMINAIRE]: the [LAMP].
  // RAB_4: a Latin-1 byte (0xA0) in [LUMCAT] arrives as UTF-8 (C2 A0).
  StatusOr<PhotometricTable> rab4 = ReadPhotometryFile(kDir + "RAB_4.ies");
  ASSERT_TRUE(rab4.ok()) << rab4.status();
  EXPECT_EQ(rab4->luminaire.substr(0, 5),
            "\xc2\xa0"
            "BAY");
  EXPECT_NEAR(rab4->luminous_width_m, 1.041667 * 0.3048, 1e-9);  // Feet.
  // RAB_2: [MORE] continues [LUMCAT].
  StatusOr<PhotometricTable> rab2 = ReadPhotometryFile(kDir + "RAB_2.ies");
  ASSERT_TRUE(rab2.ok()) << rab2.status();
  EXPECT_NE(rab2->luminaire.find("(w/center reflector & clear flat glass lens"), std::string::npos)
      << rab2->luminaire;
}

TEST(EulumdatReader, RealFileDetails) {
  StatusOr<PhotometricTable> panel =
      ReadPhotometryFile(kDir + "LEDVANCE_BIOLUX_HCL_PL600_4058075724549.ldt");
  ASSERT_TRUE(panel.ok()) << panel.status();
  EXPECT_EQ(panel->lamp_flux_lm, 4400.0);
  EXPECT_EQ(panel->luminaire, "LEDVANCE GmbH BIOLUX HCL PL 600 S 40W TW ZB (4058075724549)");
  EXPECT_EQ(panel->light_output_ratio, 1.0);
  EXPECT_NEAR(panel->luminous_length_m, 0.553, 1e-12);
  // Isym 4 unfolds C0-C90 into the whole circle: C = 120 is C = 60.
  EXPECT_NEAR(panel->IntensityCd(120.0, 30.0), panel->IntensityCd(60.0, 30.0), 1e-9);
  EXPECT_NEAR(panel->IntensityCd(300.0, 30.0), panel->IntensityCd(60.0, 30.0), 1e-9);
}

// ---- Tiny hand-made files ----

// An IES file with 3 vertical angles (0, 45, 90) and the given horizontal
// angles and candela rows.
std::string TinyIes(const std::string& horizontal, int horizontal_count, const std::string& candela,
                    const std::string& header = "IESNA:LM-63-2002",
                    const std::string& tilt = "TILT=NONE", const std::string& multiplier = "2") {
  return header + "\r\n[TEST]tiny\r\n[LUMCAT]Tiny\r\n[MORE]one\r\n" + tilt + "\r\n1 1000 " +
         multiplier + " 3 " + std::to_string(horizontal_count) +
         " 1 2 0.1 0.2 0.0\r\n1 1 12.5\r\n0 45 90\r\n" + horizontal + "\r\n" + candela + "\r\n";
}

TEST(IesReader, TinyAxialIsExact) {
  StatusOr<PhotometricTable> t = ParseIes(TinyIes("0", 1, "100 50 0"), "tiny.ies");
  ASSERT_TRUE(t.ok()) << t.status();
  EXPECT_EQ(t->luminaire, "Tiny one");
  EXPECT_EQ(t->symmetry, PhotometricSymmetry::kAxial);
  EXPECT_EQ(t->input_power_w, 12.5);
  EXPECT_EQ(t->lamp_flux_lm, 1000.0);
  // Multiplier 2: 200, 100, 0 cd at 0, 45, 90 degrees; linear between.
  EXPECT_DOUBLE_EQ(t->IntensityCd(77.0, 0.0), 200.0);
  EXPECT_DOUBLE_EQ(t->IntensityCd(10.0, 22.5), 150.0);
  EXPECT_DOUBLE_EQ(t->IntensityCd(200.0, 67.5), 50.0);
  EXPECT_EQ(t->IntensityCd(0.0, 120.0), 0.0);  // Above the measured range.
  // Flux of the interpolant by the closed form per interval.
  const double a = kPi / 4, b = kPi / 2;
  auto seg = [](double a, double b, double ia, double ib) {
    const double h = b - a;
    return ia * (std::cos(a) - std::cos(b)) +
           (ib - ia) / h * (std::sin(b) - std::sin(a) - h * std::cos(b));
  };
  const double expected = 2 * kPi * (seg(0, a, 200, 100) + seg(a, b, 100, 0));
  EXPECT_NEAR(t->flux_lm, expected, 1e-9 * expected);
}

TEST(IesReader, QuadrantsUnfoldByMirrors) {
  // C0: 100 50 0; C90: 40 20 0. Quadrant symmetry: C180 = C0, C270 = C90.
  StatusOr<PhotometricTable> t = ParseIes(TinyIes("0 90", 2, "100 50 0\r\n40 20 0"), "q.ies");
  ASSERT_TRUE(t.ok()) << t.status();
  EXPECT_EQ(t->symmetry, PhotometricSymmetry::kQuadrants);
  ASSERT_EQ(t->c_deg, (std::vector<double>{0, 90, 180, 270, 360}));
  EXPECT_DOUBLE_EQ(t->IntensityCd(45.0, 0.0), 140.0);    // (200 + 80) / 2
  EXPECT_DOUBLE_EQ(t->IntensityCd(135.0, 45.0), 70.0);   // (40 + 100) / 2
  EXPECT_DOUBLE_EQ(t->IntensityCd(180.0, 45.0), 100.0);  // = C0
  EXPECT_DOUBLE_EQ(t->IntensityCd(270.0, 22.5), 60.0);   // = C90, (80 + 40) / 2
  EXPECT_DOUBLE_EQ(t->IntensityCd(-45.0, 0.0), 140.0);   // 315 = 45 mirrored
  double d_dc = 0, d_dg = 0;
  t->IntensityCd(30.0, 0.0, &d_dc, &d_dg);
  EXPECT_DOUBLE_EQ(d_dc, (80.0 - 200.0) / 90.0);
}

TEST(IesReader, BilateralC0C180Mirrors) {
  // C0: 100, C90: 60, C180: 20 (at the nadir); C270 must equal C90, C300 = C60.
  StatusOr<PhotometricTable> t = ParseIes(TinyIes("0 90 180", 3, "50 0 0 30 0 0 10 0 0"), "b.ies");
  ASSERT_TRUE(t.ok()) << t.status();
  EXPECT_EQ(t->symmetry, PhotometricSymmetry::kAboutC0C180);
  EXPECT_DOUBLE_EQ(t->IntensityCd(270.0, 0.0), 60.0);
  EXPECT_DOUBLE_EQ(t->IntensityCd(300.0, 0.0), t->IntensityCd(60.0, 0.0));
  EXPECT_DOUBLE_EQ(t->IntensityCd(60.0, 0.0), 100.0 - 40.0 * 60.0 / 90.0);
}

TEST(IesReader, BilateralC90C270Mirrors) {
  // C90: 100, C180: 60, C270: 20. Mirror about C90-C270: C0 = C180, C45 = C135.
  StatusOr<PhotometricTable> t =
      ParseIes(TinyIes("90 180 270", 3, "50 0 0 30 0 0 10 0 0"), "b90.ies");
  ASSERT_TRUE(t.ok()) << t.status();
  EXPECT_EQ(t->symmetry, PhotometricSymmetry::kAboutC90C270);
  EXPECT_DOUBLE_EQ(t->IntensityCd(0.0, 0.0), 60.0);
  EXPECT_DOUBLE_EQ(t->IntensityCd(45.0, 0.0), t->IntensityCd(135.0, 0.0));
  EXPECT_DOUBLE_EQ(t->IntensityCd(315.0, 0.0), t->IntensityCd(225.0, 0.0));
  EXPECT_DOUBLE_EQ(t->IntensityCd(135.0, 0.0), 80.0);
}

TEST(IesReader, FullCircleStoppingShortJoinsPlaneZero) {
  // 0, 120, 240: the interval 240-360 interpolates towards C0.
  StatusOr<PhotometricTable> t = ParseIes(TinyIes("0 120 240", 3, "30 0 0 60 0 0 90 0 0"), "n.ies");
  ASSERT_TRUE(t.ok()) << t.status();
  EXPECT_EQ(t->symmetry, PhotometricSymmetry::kNone);
  EXPECT_DOUBLE_EQ(t->IntensityCd(300.0, 0.0), (180.0 + 60.0) / 2);
  EXPECT_DOUBLE_EQ(t->IntensityCd(60.0, 0.0), (60.0 + 120.0) / 2);
}

TEST(IesReader, EditionsTiltIncludeAndTiltFile) {
  for (const char* header : {"IESNA:LM-63-1995", "IESNA91", "IES:LM-63-2019", "[TEST]1986"}) {
    StatusOr<PhotometricTable> t = ParseIes(TinyIes("0", 1, "100 50 0", header), "e.ies");
    ASSERT_TRUE(t.ok()) << header << ": " << t.status();
  }
  EXPECT_EQ(ParseIes(TinyIes("0", 1, "1 1 0", "IES:LM-63-2019"), "e.ies")->format,
            "IES LM-63-2019");
  EXPECT_EQ(ParseIes(TinyIes("0", 1, "1 1 0", "[TEST]x"), "e.ies")->format, "IES LM-63-1986");
  StatusOr<PhotometricTable> inc =
      ParseIes(TinyIes("0", 1, "100 50 0", "IESNA:LM-63-2002",
                       "TILT=INCLUDE\r\n1\r\n3\r\n0 45 90\r\n1 0.9 0.5"),
               "tilt.ies");
  ASSERT_TRUE(inc.ok()) << inc.status();
  EXPECT_EQ(inc->tilt.lamp_to_luminaire_geometry, 1);
  EXPECT_DOUBLE_EQ(inc->tilt.Factor(67.5), 0.7);
  EXPECT_DOUBLE_EQ(inc->IntensityCd(0.0, 0.0), 200.0);
  PhotometryReadOptions options;
  options.read_tilt_file = [](const std::string& name) -> StatusOr<std::string> {
    if (name == "lamp.tlt") return std::string("2\n2\n0 90\n1 0.5\n");
    return NotFoundError(name + " not found");
  };
  StatusOr<PhotometricTable> file =
      ParseIes(TinyIes("0", 1, "100 50 0", "IESNA:LM-63-2002", "TILT=lamp.tlt"), "t.ies", options);
  ASSERT_TRUE(file.ok()) << file.status();
  EXPECT_DOUBLE_EQ(file->tilt.Factor(45.0), 0.75);
  EXPECT_EQ(file->tilt.lamp_to_luminaire_geometry, 2);
}

TEST(IesReader, CommasAndLoneCrSeparate) {
  std::string text = TinyIes("0", 1, "100,50,0");
  for (char& c : text)
    if (c == '\n') c = ' ';  // CR only, as old Mac files.
  StatusOr<PhotometricTable> t = ParseIes(text, "cr.ies");
  ASSERT_TRUE(t.ok()) << t.status();
  EXPECT_DOUBLE_EQ(t->IntensityCd(0.0, 45.0), 100.0);
}

TEST(IesReader, BallastLampFactorScalesIn1995Only) {
  auto with_factors = [](const char* header) {
    std::string text = TinyIes("0", 1, "100 50 0", header);
    const size_t at = text.find("1 1 12.5");
    text.replace(at, 8, "0.5 0.8 12.5");
    return ParseIes(text, "bf.ies");
  };
  EXPECT_DOUBLE_EQ(with_factors("IESNA:LM-63-1995")->IntensityCd(0.0, 0.0), 200 * 0.5 * 0.8);
  EXPECT_DOUBLE_EQ(with_factors("IESNA:LM-63-2002")->IntensityCd(0.0, 0.0), 200 * 0.5);
}

// A tiny EULUMDAT file: Mc planes of 3 gamma angles (0, 45, 90), lamp sets as
// given ("count\ntype\nflux\ncct\ncri\nwatts" each), stored planes' values.
std::string TinyLdt(int isym, int mc, double dc, const std::string& lamp_sets, int set_count,
                    const std::string& values) {
  std::string s = "Maker\r\n1\r\n" + std::to_string(isym) + "\r\n" + std::to_string(mc) + "\r\n";
  std::ostringstream dc_text;
  dc_text << dc;
  s += dc_text.str() + "\r\n3\r\n45\r\nreport\r\nTiny LDT\r\n123\r\ntiny.ldt\r\ndate\r\n";
  s += "600\r\n600\r\n50\r\n550\r\n0\r\n10\r\n10\r\n10\r\n10\r\n100\r\n90,0\r\n1\r\n0\r\n";
  s += std::to_string(set_count) + "\r\n" + lamp_sets;
  for (int i = 0; i < 10; ++i) s += "0,5\r\n";
  for (int i = 0; i < mc; ++i) {
    std::ostringstream c;
    c << i * dc;
    s += c.str() + "\r\n";
  }
  s += "0\r\n45\r\n90\r\n" + values;
  return s;
}

std::string Values(std::initializer_list<double> v) {
  std::string s;
  for (double x : v) {
    std::ostringstream o;
    o << x;
    std::string t = o.str();
    for (char& c : t)
      if (c == '.') c = ',';  // Decimal commas, as many European tools write.
    s += t + "\r\n";
  }
  return s;
}

const char kOneSet[] = "1\r\nLED\r\n2000\r\n3000\r\n80\r\n20,5\r\n";

TEST(EulumdatReader, Isym1AxialWithDecimalCommas) {
  StatusOr<PhotometricTable> t =
      ParseEulumdat(TinyLdt(1, 1, 0, kOneSet, 1, Values({100, 50.5, 0})), "a.ldt");
  ASSERT_TRUE(t.ok()) << t.status();
  EXPECT_EQ(t->symmetry, PhotometricSymmetry::kAxial);
  EXPECT_EQ(t->luminaire, "Maker Tiny LDT (123)");
  // cd/klm × 2000 lm / 1000.
  EXPECT_DOUBLE_EQ(t->IntensityCd(0.0, 45.0), 101.0);
  EXPECT_DOUBLE_EQ(t->input_power_w, 20.5);
  EXPECT_DOUBLE_EQ(t->light_output_ratio, 0.9);
  EXPECT_NEAR(t->luminous_width_m, 0.55, 1e-12);  // Width 0: circular.
}

TEST(EulumdatReader, AllSymmetriesUnfoldConsistently) {
  // Mc = 4 (Dc = 90): C0 = 10, C90 = 20, C180 = 30, C270 = 40 at the nadir.
  auto nadir = [](const StatusOr<PhotometricTable>& t, double c) {
    return t->IntensityCd(c, 0.0) / 2.0;  // 2000 lm lamps: cd/klm × 2.
  };
  StatusOr<PhotometricTable> none = ParseEulumdat(
      TinyLdt(0, 4, 90, kOneSet, 1, Values({10, 0, 0, 20, 0, 0, 30, 0, 0, 40, 0, 0})), "0.ldt");
  ASSERT_TRUE(none.ok()) << none.status();
  EXPECT_DOUBLE_EQ(nadir(none, 315), 25.0);  // Between C270 (40) and C360 = C0 (10).
  StatusOr<PhotometricTable> c0 =
      ParseEulumdat(TinyLdt(2, 4, 90, kOneSet, 1, Values({10, 0, 0, 20, 0, 0, 30, 0, 0})), "2.ldt");
  ASSERT_TRUE(c0.ok()) << c0.status();
  EXPECT_DOUBLE_EQ(nadir(c0, 270), 20.0);
  EXPECT_DOUBLE_EQ(nadir(c0, 315), 15.0);
  StatusOr<PhotometricTable> c90 =
      ParseEulumdat(TinyLdt(3, 4, 90, kOneSet, 1, Values({20, 0, 0, 30, 0, 0, 40, 0, 0})), "3.ldt");
  ASSERT_TRUE(c90.ok()) << c90.status();
  EXPECT_DOUBLE_EQ(nadir(c90, 0), 30.0);  // C0 = C180.
  EXPECT_DOUBLE_EQ(nadir(c90, 45), 25.0);
  StatusOr<PhotometricTable> quad =
      ParseEulumdat(TinyLdt(4, 4, 90, kOneSet, 1, Values({10, 0, 0, 20, 0, 0})), "4.ldt");
  ASSERT_TRUE(quad.ok()) << quad.status();
  EXPECT_DOUBLE_EQ(nadir(quad, 180), 10.0);
  EXPECT_DOUBLE_EQ(nadir(quad, 225), 15.0);
}

TEST(EulumdatReader, SecondLampSetScalesIntensityAndPower) {
  const std::string two_sets = std::string(kOneSet) + "2\r\nLED\r\n3000\r\n4000\r\n80\r\n31\r\n";
  const std::string text = TinyLdt(1, 1, 0, two_sets, 2, Values({100, 50, 0}));
  PhotometryReadOptions options;
  options.eulumdat_lamp_set = 1;
  StatusOr<PhotometricTable> second = ParseEulumdat(text, "s.ldt", options);
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_DOUBLE_EQ(second->IntensityCd(0.0, 0.0), 300.0);
  EXPECT_DOUBLE_EQ(second->input_power_w, 31.0);
  EXPECT_DOUBLE_EQ(ParseEulumdat(text, "s.ldt")->IntensityCd(0.0, 0.0), 200.0);
  options.eulumdat_lamp_set = 2;
  const StatusOr<PhotometricTable> missing = ParseEulumdat(text, "s.ldt", options);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().message(), "s.ldt: line 26: lamp set 3 was asked for, the file has 2");
}

TEST(PhotometricTable, DirectionsAndAngles) {
  double c = 0, g = 0;
  LocalDirectionToCGammaDeg(Vec3(0, 0, -1), &c, &g);
  EXPECT_DOUBLE_EQ(g, 0.0);
  LocalDirectionToCGammaDeg(Vec3(0, 1, 0), &c, &g);
  EXPECT_DOUBLE_EQ(c, 90.0);
  EXPECT_DOUBLE_EQ(g, 90.0);
  LocalDirectionToCGammaDeg(Vec3(1, -1, -std::sqrt(2.0)), &c, &g);
  EXPECT_NEAR(c, 315.0, 1e-12);
  EXPECT_NEAR(g, 45.0, 1e-12);
  // At the nadir round-off in x and y must not choose a C plane.
  LocalDirectionToCGammaDeg(Vec3(1e-17, 3e-17, -1), &c, &g);
  EXPECT_EQ(c, 0.0);
  const Vec3 d = LocalDirection(315.0, 45.0);
  EXPECT_NEAR((d - Vec3(0.5, -0.5, -std::sqrt(0.5))).norm(), 0.0, 1e-12);
}

// testdata/photometry/bad/ (made by make_bad_files.py): one message each,
// naming the file and the line of the defect.
struct BadCase {
  const char* file;
  StatusCode code;
  const char* message;  // After "<path>: "; "{bad_dir}" stands for the folder of the bad files.
};

class BadFile : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadFile, OneClearMessage) {
  const BadCase& c = GetParam();
  const std::string path = kDir + "bad/" + c.file;
  StatusOr<PhotometricTable> table = ReadPhotometryFile(path);
  ASSERT_FALSE(table.ok()) << c.file << " was accepted";
  EXPECT_EQ(table.status().code(), c.code) << table.status();
  std::string expected = c.message;
  const std::string placeholder = "{bad_dir}";
  if (const size_t at = expected.find(placeholder); at != std::string::npos)
    expected.replace(at, placeholder.size(), kDir + "bad");
  EXPECT_EQ(table.status().message(), path + ": " + expected);
}

INSTANTIATE_TEST_SUITE_P(
    Photometry, BadFile,
    ::testing::Values(
        BadCase{"truncated.ies", StatusCode::kInvalidArgument,
                "line 22: the file ends where the candela multiplier should follow (truncated, or "
                "a count too large)"},
        BadCase{"wrong_counts.ies", StatusCode::kInvalidArgument,
                "line 22: the counts here (38 vertical \u00d7 1 horizontal angles) call for 77 "
                "more numbers, but the file has only 75 (truncated, or wrong counts)"},
        BadCase{"non_numeric.ies", StatusCode::kInvalidArgument,
                "line 28: the candela value at horizontal angle 0, vertical angle 52.5 is '9O', "
                "not a number"},
        BadCase{"tilt_file_missing.ies", StatusCode::kNotFound,
                "line 21: tilt file 'DLED6R8Y.TLT' cannot be read: "
                "{bad_dir}/DLED6R8Y.TLT: cannot open file (No "
                "such file or directory)"},
        BadCase{"negative_candela.ies", StatusCode::kInvalidArgument,
                "line 27: the candela value at horizontal angle 0, vertical angle 2.5 is negative "
                "(-268)"},
        BadCase{"unknown_photometric_type.ies", StatusCode::kInvalidArgument,
                "line 22: unknown photometric type 4 (1 = type C, 2 = type B, 3 = type A)"},
        BadCase{"type_b.ies", StatusCode::kUnimplemented,
                "line 22: photometric type 2 (type B, floodlights and automotive) is not "
                "supported; radiopt reads type C (1)"},
        BadCase{"no_tilt.ies", StatusCode::kInvalidArgument,
                "line 3: the file ends without a TILT= line (TILT=NONE, TILT=INCLUDE or "
                "TILT=<file> must come before the photometric data); is this an IES LM-63 file?"},
        BadCase{"truncated.ldt", StatusCode::kInvalidArgument,
                "line 501: the file ends after line 500, but its counts (Mc 36, Ng 19, 1 lamp "
                "sets, Isym 0: 36 stored planes) need 781 lines (truncated, or wrong counts)"},
        BadCase{"unknown_symmetry.ldt", StatusCode::kInvalidArgument,
                "line 3: Isym (the symmetry indicator) is 7, expected a whole number from 0 to 4"},
        BadCase{"wrong_counts.ldt", StatusCode::kInvalidArgument,
                "line 4: Mc 34 planes \u00d7 Dc 10 degrees = 340, not 360: Mc (line 4) or Dc (line "
                "5) is wrong"},
        BadCase{"non_numeric.ldt", StatusCode::kInvalidArgument,
                "line 79: gamma angle 1 is 'zero', not a number"},
        BadCase{"negative_intensity.ldt", StatusCode::kInvalidArgument,
                "line 98: the intensity at C 0, gamma 0 is negative (-449.42)"}),
    [](const ::testing::TestParamInfo<BadCase>& info) { return TestName(info.param.file); });

TEST(PhotometryReader, ExtensionAndMissingFile) {
  StatusOr<PhotometricTable> txt = ReadPhotometryFile(kDir + "README.md");
  ASSERT_FALSE(txt.ok());
  EXPECT_EQ(txt.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(txt.status().message().find("must end in .ies"), std::string::npos);
  StatusOr<PhotometricTable> missing = ReadPhotometryFile(kDir + "no_such.ies");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
}

// A fuzzer's input (kept in testdata/fuzz/regressions/photometry/): one
// candela value of 128.31e308 parses as a finite number but its integral
// overflows. It must be refused, not read with an infinite flux.
TEST(PhotometryReader, IntensitiesWhoseFluxOverflowsAreRefused) {
  const std::string path =
      std::string(RADIOPT_TESTDATA_DIR) + "/fuzz/regressions/photometry/flux_overflow.ldt";
  StatusOr<PhotometricTable> table = ReadPhotometryFile(path);
  ASSERT_FALSE(table.ok()) << "flux " << table->flux_lm;
  EXPECT_EQ(table.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(table.status().message().rfind(path + ":", 0), 0u) << table.status();
  EXPECT_NE(table.status().message().find("integrated flux is not finite"), std::string::npos)
      << table.status();
}

}  // namespace
}  // namespace radiopt
