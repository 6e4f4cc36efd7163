// The inputs of `pavedem calibrate compaction` (calibration/compaction.hpp): the lab compaction file and --param.
// The driver and the twin experiment are tests/py/test_calibrate_compaction.py.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "pavedem/calibration/compaction.hpp"
#include "pavedem/core/types.hpp"

using namespace pavedem::calibration;

namespace {

std::string error_of(const std::string& text) {
  try {
    parse_compaction_lab(text, "lab.csv");
  } catch (const pavedem::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(CompactionLab, ReadsTheColumnsByNameWithCommentsAndWeights) {
  const CompactionLab a = parse_compaction_lab("# SGC\n\nheight_mm, gyration\n 30.5 ,0\n29.25,10\n", "a.csv");
  EXPECT_EQ(a.quantity, "height_mm");
  EXPECT_EQ(a.gyrations, (std::vector<int>{0, 10}));
  EXPECT_EQ(a.values, (std::vector<double>{30.5, 29.25}));
  EXPECT_EQ(a.weights, (std::vector<double>{1.0, 1.0}));
  EXPECT_EQ(a.lines, (std::vector<std::size_t>{4, 5}));
  // %Gmm is taken when the file has both; a weight column is read.
  const CompactionLab b = parse_compaction_lab("gyration,height_mm,gmm_percent,weight\n1,30,85.5,2\n", "b.csv");
  EXPECT_EQ(b.quantity, "gmm_percent");
  EXPECT_EQ(b.values, (std::vector<double>{85.5}));
  EXPECT_EQ(b.weights, (std::vector<double>{2.0}));
}

TEST(CompactionLab, EveryProblemHasFileLineAndColumn) {
  const std::string e = error_of("gyration,gmm_percent,weight\n1,85,1\n1,86,1\n3,x,1\n4,101,-2\n5,90\n");
  EXPECT_NE(e.find("lab.csv:3:1: column 'gyration': 1 after 1 (line 2)"), std::string::npos) << e;
  EXPECT_NE(e.find("lab.csv:4:2: column 'gmm_percent': 'x' is not a number"), std::string::npos) << e;
  EXPECT_NE(e.find("lab.csv:5:2: column 'gmm_percent': 101 %"), std::string::npos) << e;
  EXPECT_NE(e.find("lab.csv:5:3: column 'weight': '-2' is not a number >= 0"), std::string::npos) << e;
  EXPECT_NE(e.find("lab.csv:6: 2 cells where the header (line 1) has 3"), std::string::npos) << e;
  EXPECT_NE(error_of("gyration\n1\n").find("lab.csv:1: missing column 'gmm_percent' or 'height_mm'"),
            std::string::npos);
  EXPECT_NE(error_of("# only\n").find("no header line"), std::string::npos);
  EXPECT_NE(error_of("gyration,gmm_percent,weight\n1,85,0\n").find("every weight is 0"), std::string::npos);
  EXPECT_NE(error_of("gyration,gmm_percent\n0,85\n").find("lab.csv:2: the last gyration is 0"), std::string::npos);
}

TEST(CompactionParam, ParsesKeyAndBoundsAndRefusesBadOnes) {
  const CompactionParam p = parse_compaction_param("interaction[0].friction=0.2:0.8");
  EXPECT_EQ(p.key, "interaction[0].friction");
  EXPECT_EQ(p.lo, 0.2);
  EXPECT_EQ(p.hi, 0.8);
  for (const char* bad : {"friction", "=1:2", "a.b=1", "a.b=x:2", "a.b=1:inf", "a.b=2:1", "a.b=1:1",
                          "simulation.seed=1:2", "gyratory.gyrations=1:9"}) {
    try {
      parse_compaction_param(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const pavedem::InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(std::string("--param ") + bad + ":", 0), 0u) << e.what();
    }
  }
}

TEST(CompactionParam, TomlFloatAlwaysReadsAsAFloat) {
  EXPECT_EQ(toml_float(2e8), "200000000.0");
  EXPECT_EQ(toml_float(0.5), "0.5");
  EXPECT_EQ(toml_float(-1.0), "-1.0");
  EXPECT_EQ(toml_float(1e-5), "1e-05");
  EXPECT_EQ(toml_float(1e300), "1e+300");
}

TEST(CompactionLab, TheLabLikeExampleMeetsTheSuperpaveCriteriaItClaims) {
  // examples/compaction/dense_ac_lab_like.csv: 87.5 %Gmm at N_ini = 8, 96.0 at N_des = 100, linear in log N.
  const CompactionLab lab =
      read_compaction_lab(std::string(PAVEDEM_SOURCE_DIR) + "/examples/compaction/dense_ac_lab_like.csv");
  ASSERT_EQ(lab.quantity, "gmm_percent");
  ASSERT_EQ(lab.gyrations.size(), 100u);
  EXPECT_EQ(lab.gyrations.front(), 1);
  EXPECT_EQ(lab.gyrations.back(), 100);
  EXPECT_NEAR(lab.values[7], 87.5, 1e-4);
  EXPECT_NEAR(lab.values[99], 96.0, 1e-4);
  const double slope = (lab.values[99] - lab.values[7]) / std::log10(100.0 / 8.0);
  for (std::size_t k = 0; k < lab.values.size(); ++k)
    EXPECT_NEAR(lab.values[k], lab.values[7] + slope * std::log10(lab.gyrations[k] / 8.0), 1e-4) << k;
}
