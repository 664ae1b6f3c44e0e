// --quiet, --verbose and --progress on every sub-command, and the precision of the numbers in
// the files the program writes (times 1 ns, lengths 0.1 mm, SNR 0.01 dB, angles 1e-6 deg).
#include "run_program.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using usbl::test::read_file;
using usbl::test::run_usbl;

namespace {

namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  const auto dir = fs::temp_directory_path() / ("usbl_console_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::vector<std::string> split(const std::string& line, char separator) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  for (std::string field; std::getline(in, field, separator);) fields.push_back(field);
  return fields;
}

/// Digits after the decimal point of a number written as text ("0.05" -> 2, "12" -> 0).
int decimals_of(const std::string& number) {
  const auto dot = number.find('.');
  if (dot == std::string::npos) return 0;
  const auto exponent = number.find_first_of("eE");
  EXPECT_EQ(exponent, std::string::npos) << number << ": no exponent notation in the files";
  return static_cast<int>(number.size() - dot - 1);
}

/// Checks every value of a CSV file: the column's unit (its name's suffix) sets the most
/// decimals it may have. Returns the number of values checked.
int check_csv_decimals(const fs::path& path, const std::map<std::string, int>& by_column) {
  std::istringstream in(read_file(path));
  std::string line;
  std::getline(in, line);
  const auto columns = split(line, ',');
  int checked = 0;
  while (std::getline(in, line)) {
    const auto fields = split(line, ',');
    for (std::size_t k = 0; k < fields.size() && k < columns.size(); ++k) {
      const auto it = by_column.find(columns[k]);
      if (it == by_column.end() || fields[k].empty()) continue;
      EXPECT_LE(decimals_of(fields[k]), it->second) << path.filename().string() << " column " << columns[k] << ": '"
                                                    << fields[k] << "' beyond " << it->second << " decimals";
      ++checked;
    }
  }
  return checked;
}

}  // namespace

TEST(Console, EverySubcommandTakesQuietAndVerboseAndTheLongOnesProgress) {
  for (const std::string sub :
       {"process", "calibrate", "simulate", "validate", "geometry", "influence", "export", "import", "soundspeed"}) {
    const auto r = run_usbl(sub + " --help");
    ASSERT_EQ(r.exit_status, 0) << sub;
    EXPECT_NE(r.out.find("--quiet"), std::string::npos) << sub << " --help lists no --quiet";
    EXPECT_NE(r.out.find("--verbose"), std::string::npos) << sub << " --help lists no --verbose";
    const bool long_work =
        sub == "process" || sub == "calibrate" || sub == "simulate" || sub == "validate" || sub == "geometry";
    EXPECT_EQ(r.out.find("--progress") != std::string::npos, long_work) << sub << ": --progress only on long work";
  }
}

TEST(Console, QuietSilencesNotesAndVerboseNamesTheWrittenFile) {
  const auto dir = temp_dir("influence");
  const std::string base = "influence --format csv --out " + (dir / "table.csv").string();
  const auto normal = run_usbl(base);
  ASSERT_EQ(normal.exit_status, 0) << normal.err;
  EXPECT_EQ(normal.err, "");
  const auto verbose = run_usbl(base + " --verbose");
  EXPECT_NE(verbose.err.find("wrote " + (dir / "table.csv").string()), std::string::npos) << verbose.err;
  // 45 degC is outside UNESCO 1983's 0-40 degC: a warning, unless --quiet.
  const std::string hot = "soundspeed --temperature-c 45 --salinity-ppt 35 --depth-m 10";
  const auto warned = run_usbl(hot);
  ASSERT_EQ(warned.exit_status, 0) << warned.err;
  EXPECT_NE(warned.err.find("warning"), std::string::npos) << warned.err;
  const auto quiet = run_usbl(hot + " --quiet");
  EXPECT_EQ(quiet.err, "") << "--quiet prints errors only";
  EXPECT_EQ(quiet.out, warned.out) << "--quiet changes the messages, not the result";
  // The influence table: angles 1e-6 deg, errors 0.1 mm, relative errors 1e-9.
  EXPECT_GT(check_csv_decimals(dir / "table.csv", {{"angle_deg", 6},
                                                   {"eps_x_m", 4},
                                                   {"eps_y_m", 4},
                                                   {"eps_z_m", 4},
                                                   {"eps_h_m", 4},
                                                   {"rel_x", 9},
                                                   {"rel_h", 9}}),
            0);
  fs::remove_all(dir);
}

TEST(Console, SimulateProgressOffATerminalAndFilesAtPhysicalPrecision) {
  const auto dir = temp_dir("simulate");
  const auto scenario = fs::path(USBL_SOURCE_DIR) / "samples" / "sample_scenario.yaml";
  const auto r =
      run_usbl("simulate --scenario " + scenario.string() + " --out " + dir.string() + " --progress --verbose");
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_NE(r.err.find('\r'), std::string::npos) << "--progress shows progress although stderr is a file";
  EXPECT_NE(r.err.find("wrote " + (dir / "truth.csv").string()), std::string::npos) << "--verbose lists the files";
  const std::map<std::string, int> navigation{{"time_s", 9},      {"east_m", 4},    {"north_m", 4}, {"up_m", 4},
                                              {"heading_deg", 6}, {"pitch_deg", 6}, {"roll_deg", 6}};
  EXPECT_GT(check_csv_decimals(dir / "nav.csv", navigation), 0);
  EXPECT_GT(check_csv_decimals(dir / "nav_true.csv", navigation), 0);
  EXPECT_GT(check_csv_decimals(dir / "pings.csv", {{"t_tx_s", 9}}), 0);
  // Per-element arrival times keep 1 ps: their differences are the TDOAs.
  EXPECT_GT(check_csv_decimals(dir / "truth.csv", {{"t_tx_s", 9},
                                                   {"t_rx_s", 9},
                                                   {"slant_range_m", 4},
                                                   {"east_m", 4},
                                                   {"x_u_m", 4},
                                                   {"cos_x", 9},
                                                   {"expected_snr_db", 2},
                                                   {"t_rx_e1_s", 12}}),
            0);
  const auto quiet = run_usbl("simulate --scenario " + scenario.string() + " --out " + (dir / "q").string() + " -q");
  EXPECT_EQ(quiet.exit_status, 0);
  EXPECT_EQ(quiet.err, "") << "--quiet: no summary line";
  fs::remove_all(dir);
}
