// `usbl calibrate` end to end: outputs on success, one-line errors and no outputs on failure.
#include "../apps/run_program.hpp"

#include <usbl/calibration/synthetic.hpp>
#include <usbl/core/units.hpp>
#include <usbl/io/config.hpp>
#include <usbl/io/fixes_file.hpp>
#include <usbl/io/navigation_file.hpp>
#include <usbl/positioning/fixes.hpp>
#include <usbl/positioning/navigation.hpp>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

namespace usbl::calibration {
namespace {

namespace fs = std::filesystem;

class CalibrateCli : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tag = std::to_string(::getpid());
    tag.insert(0, "usbl_calibrate_cli_");
    dir_ = fs::temp_directory_path() / tag;
    fs::create_directories(dir_);
    SyntheticScenarioConfig c;
    c.pings = 300;
    data_ = SyntheticScenario(c).generate(11);
    io::write_system_config(dir_ / "system.yaml", data_.config);
    io::write_navigation_csv(dir_ / "nav.csv", data_.navigation);
    io::write_fixes_csv(dir_ / "fixes.csv", data_.fixes);
  }
  void TearDown() override {
    if (std::getenv("USBL_KEEP_TEST_FILES") == nullptr) fs::remove_all(dir_);
  }
  std::string args(const std::string& extra) const {
    return "calibrate --config " + (dir_ / "system.yaml").string() + " --fixes " + (dir_ / "fixes.csv").string() +
           " --nav " + (dir_ / "nav.csv").string() + " --report " + (dir_ / "calib.json").string() + " " + extra;
  }
  fs::path dir_;
  SyntheticData data_;
};

TEST_F(CalibrateCli, WritesReportResidualsAndConfig) {
  for (const std::string method : {"paper", "wahba", "lsq"}) {
    const auto r = test::run_usbl(args("--method " + method + " --write-config " + (dir_ / "new.yaml").string() +
                                       " --residuals " + (dir_ / "res.csv").string()));
    ASSERT_EQ(r.exit_status, 0) << method << ": " << r.err;
    const std::string json = test::read_file(dir_ / "calib.json");
    for (const char* key : {"\"heading_deg\"", "\"sigma_roll_deg\"", "\"fixes_used\"", "\"fixes_rejected\"",
                            "\"before_rms\"", "\"after_rms\"", "\"iterations\"", "\"wahba\""}) {
      EXPECT_NE(json.find(key), std::string::npos) << method << ": report lacks " << key;
    }
    EXPECT_NE(json.find("\"method\": \"" + method + "\""), std::string::npos) << json.substr(0, 200);
    // The new configuration carries angles near the true 2 deg (300 pings: sigma ~0.003 deg
    // for lsq, the paper's roll ~0.2 deg; 0.5 deg bounds every method).
    const auto updated = io::load_system_config(dir_ / "new.yaml");
    EXPECT_NEAR(core::rad_to_deg(updated.installation.angles.heading_rad), 2.0, 0.5) << method;
    EXPECT_NEAR(core::rad_to_deg(updated.installation.angles.roll_rad), 2.0, 0.5) << method;
    const std::string residuals = test::read_file(dir_ / "res.csv");
    EXPECT_EQ(residuals.rfind("ping,transponder,t_rx_s,used,residual_x_u_m", 0), 0U) << residuals.substr(0, 100);
  }
}

// The noise of each group is estimated by default (report and summary say so);
// --no-estimate-noise takes the options as the noise.
TEST_F(CalibrateCli, EstimatesTheNoiseUnlessTold) {
  const auto on = test::run_usbl(args(""));
  ASSERT_EQ(on.exit_status, 0) << on.err;
  const std::string json_on = test::read_file(dir_ / "calib.json");
  EXPECT_NE(json_on.find("\"noise_estimation\": \"variance components\""), std::string::npos);
  for (const char* key : {"\"navigation_vertical\"", "\"redundancy\"", "\"estimated_sigma\"", "\"prior_sigma\""}) {
    EXPECT_NE(json_on.find(key), std::string::npos) << "report lacks " << key;
  }
  EXPECT_NE((on.out + on.err).find("noise (lsq, estimated from the residuals"), std::string::npos) << on.out << on.err;
  const auto off = test::run_usbl(args("--no-estimate-noise"));
  ASSERT_EQ(off.exit_status, 0) << off.err;
  const std::string json_off = test::read_file(dir_ / "calib.json");
  EXPECT_NE(json_off.find("\"noise_estimation\": \"off\""), std::string::npos);
  EXPECT_EQ(json_off.find("\"redundancy\""), std::string::npos);
}

TEST_F(CalibrateCli, MethodAllPutsTheThreeSideBySideAndWritesLsq) {
  const auto r = test::run_usbl(args("--method all --write-config " + (dir_ / "new.yaml").string()));
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const std::string json = test::read_file(dir_ / "calib.json");
  EXPECT_NE(json.find("\"method\": \"all\""), std::string::npos) << json.substr(0, 200);
  EXPECT_NE(json.find("\"top_level_method\": \"lsq\""), std::string::npos) << json.substr(0, 300);
  const auto rows = json.find("\"side_by_side\"");
  ASSERT_NE(rows, std::string::npos);
  for (const char* method : {"\"paper\"", "\"wahba\"", "\"lsq\""}) {
    EXPECT_NE(json.find(method, rows), std::string::npos) << "side_by_side lacks " << method;
  }
  EXPECT_NE(r.out.find("method all: paper, wahba and lsq side by side"), std::string::npos) << r.out;
  // --write-config writes the least squares' angles: the same as --method lsq would.
  const auto all = io::load_system_config(dir_ / "new.yaml");
  ASSERT_EQ(test::run_usbl(args("--method lsq --write-config " + (dir_ / "lsq.yaml").string())).exit_status, 0);
  const auto lsq = io::load_system_config(dir_ / "lsq.yaml");
  EXPECT_DOUBLE_EQ(all.installation.angles.roll_rad, lsq.installation.angles.roll_rad);
  EXPECT_DOUBLE_EQ(all.installation.angles.heading_rad, lsq.installation.angles.heading_rad);
}

TEST_F(CalibrateCli, UnknownTransponderFailsWithOneLineAndNoOutputs) {
  auto fixes = data_.fixes;
  fixes[3].transponder = "T7";
  io::write_fixes_csv(dir_ / "fixes.csv", fixes);
  const auto r = test::run_usbl(args("--write-config " + (dir_ / "new.yaml").string()));
  EXPECT_NE(r.exit_status, 0);
  EXPECT_NE(r.err.find("fixes.csv"), std::string::npos) << "names the file: " << r.err;
  EXPECT_NE(r.err.find("'T7'"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "calib.json"));
  EXPECT_FALSE(fs::exists(dir_ / "new.yaml"));
}

TEST_F(CalibrateCli, PaperMethodWithoutSecondTransponderFails) {
  auto config = data_.config;
  config.transponders[1].position_local_m.reset();
  io::write_system_config(dir_ / "system.yaml", config);
  const auto r = test::run_usbl(args("--method paper"));
  EXPECT_NE(r.exit_status, 0);
  EXPECT_NE(r.err.find("no_dual_transponder"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "calib.json"));
  // The least-squares method estimates T2's position and succeeds on the same files.
  const auto lsq = test::run_usbl(args("--method lsq"));
  EXPECT_EQ(lsq.exit_status, 0) << lsq.err;
}

TEST_F(CalibrateCli, BadNavigationNamesTheFile) {
  {
    std::ofstream(dir_ / "nav.csv") << "time_s,east_m\n0,1\n";
  }
  const auto r = test::run_usbl(args(""));
  EXPECT_NE(r.exit_status, 0);
  EXPECT_NE(r.err.find("nav.csv"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "calib.json"));
}

}  // namespace
}  // namespace usbl::calibration
