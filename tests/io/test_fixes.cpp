#include <usbl/core/errors.hpp>
#include <usbl/io/fixes_file.hpp>
#include <usbl/positioning/fixes.hpp>
#include <usbl/positioning/navigation.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace usbl::positioning;
using namespace usbl::core;
using namespace usbl::io;

TEST(Fixes, CsvRoundTripKeepsEveryField) {
  const auto dir = std::filesystem::temp_directory_path() / "usbl_test_fixes";
  std::filesystem::create_directories(dir);
  Fix ok;
  ok.ping = 3;
  ok.transponder = "T1";
  ok.status = FixStatus::ok;
  ok.t_tx_s = 3.05;
  ok.t_rx_s = 3.2;
  ok.snr_db = 31.5;
  ok.slant_range_m = 105.123456789;
  ok.tdoa_13_s = -1.25e-5;
  ok.phase_13_rad = 1.9634954084936207;
  ok.cos_x = 0.1;
  ok.cos_y = -0.2;
  ok.p_array_m = Eigen::Vector3d(10.5, -21.0, -101.0);
  Fix missed;
  missed.ping = 4;
  missed.transponder = "T2";
  missed.status = FixStatus::no_detection;
  missed.t_tx_s = 4.05;
  usbl::io::write_fixes_csv(dir / "fixes.csv", {ok, missed});
  const auto back = usbl::io::read_fixes_csv(dir / "fixes.csv");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].status, FixStatus::ok);
  // Written at physical precision: lengths to 0.1 mm, phases to 1e-9 rad.
  EXPECT_DOUBLE_EQ(*back[0].slant_range_m, 105.1235) << "105.123456789 m to 0.1 mm";
  EXPECT_DOUBLE_EQ(*back[0].phase_13_rad, 1.963495408) << "to 1e-9 rad";
  EXPECT_FALSE(back[0].tdoa_24_s);
  EXPECT_FALSE(back[0].p_local_m);
  EXPECT_EQ(back[1].status, FixStatus::no_detection);
  EXPECT_FALSE(back[1].t_rx_s);
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    EXPECT_EQ(entry.path().filename(), "fixes.csv") << "no temporary file may remain";
  }
  std::filesystem::remove_all(dir);
}

TEST(Fixes, UnknownStatusNamesLine) {
  const auto path = std::filesystem::temp_directory_path() / "usbl_test_fixes_bad.csv";
  {
    std::ofstream out(path);
    const auto& columns = usbl::io::fixes_csv_columns();
    for (std::size_t k = 0; k < columns.size(); ++k) out << (k ? "," : "") << columns[k];
    out << "\n0,T1,wobbly,0.05" << std::string(15, ',') << "\n";
  }
  try {
    (void)usbl::io::read_fixes_csv(path);
    FAIL() << "unknown status accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(":2: unknown status 'wobbly'"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(Fixes, HugePingNumberIsAnInputErrorNotAnOverflow) {
  // Fuzz finding (fuzz/fuzz_fixes.cpp): a 90-digit ping number must be refused, not cast to int
  // (undefined behaviour).
  std::string text;
  const auto& columns = usbl::io::fixes_csv_columns();
  for (std::size_t k = 0; k < columns.size(); ++k) text += (k ? "," : "") + columns[k];
  text += "\n5555555555555555555555555555555555555555,T1,no_detection,0.05" + std::string(15, ',') + "\n";
  std::istringstream in(text);
  try {
    (void)usbl::io::read_fixes_csv(in, "huge.csv");
    FAIL() << "a ping number beyond int accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("huge.csv:2: ping must be a whole number"), std::string::npos) << e.what();
  }
}

TEST(Fixes, FlagsColumnRoundTripsAndIsOptionalOnRead) {
  // The extension column `flags` (e.g. dc_offset) is written last; files without it (older
  // files, or files from other tools) still read, with empty flags.
  Fix f;
  f.ping = 1;
  f.transponder = "T1";
  f.status = FixStatus::dropout;
  f.t_tx_s = 0.3;
  f.t_rx_s = 0.36;
  f.flags = "dc_offset";
  const auto path = std::filesystem::temp_directory_path() / "usbl_test_fixes_flags.csv";
  usbl::io::write_fixes_csv(path, {f});
  const auto back = usbl::io::read_fixes_csv(path);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].flags, "dc_offset");
  EXPECT_EQ(back[0].status, FixStatus::dropout);
  std::filesystem::remove(path);

  std::string text;
  const auto& columns = usbl::io::fixes_csv_columns();
  for (std::size_t k = 0; k < columns.size(); ++k) text += (k ? "," : "") + columns[k];
  text += "\n0,T1,reply_overlap,0.05" + std::string(15, ',') + "\n";
  std::istringstream in(text);
  const auto old = usbl::io::read_fixes_csv(in, "old.csv");
  ASSERT_EQ(old.size(), 1u);
  EXPECT_TRUE(old[0].flags.empty());
  EXPECT_EQ(old[0].status, FixStatus::reply_overlap);
}

TEST(Fixes, TrackedAndFilteredColumnsRoundTripAndAreOptionalOnRead) {
  Fix f;
  f.ping = 2;
  f.transponder = "T1";
  f.status = FixStatus::ambiguous;
  f.t_tx_s = 0.5;
  f.t_rx_s = 0.56;
  f.tracked = true;
  f.filtered_m = Eigen::Vector3d(12.34567, -8.5, -40.25);
  f.filtered_sigma_m = Eigen::Vector3d(0.25, 0.3, 0.05);
  const auto path = std::filesystem::temp_directory_path() / "usbl_test_fixes_filtered.csv";
  Fix plain;
  plain.transponder = "T2";
  usbl::io::write_fixes_csv(path, {f, plain});
  const auto back = usbl::io::read_fixes_csv(path);
  std::filesystem::remove(path);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_TRUE(back[0].tracked);
  ASSERT_TRUE(back[0].filtered_m && back[0].filtered_sigma_m);
  // Written to 0.1 mm.
  EXPECT_NEAR((*back[0].filtered_m - *f.filtered_m).norm(), 0.0, 1e-4);
  EXPECT_NEAR((*back[0].filtered_sigma_m - *f.filtered_sigma_m).norm(), 0.0, 1e-4);
  EXPECT_FALSE(back[1].tracked);
  EXPECT_FALSE(back[1].filtered_m) << "no track: empty columns";
  std::istringstream bad("ping,transponder,status,t_tx_s,t_rx_s,snr_db,slant_range_m,tdoa_13_s,tdoa_24_s,"
                         "phase_13_rad,phase_24_rad,cos_x,cos_y,x_u_m,y_u_m,z_u_m,east_m,north_m,up_m,tracked\n"
                         "0,T1,ok,0.05,0.1,30,20,,,,,0,0,0,0,-20,,,,yes\n");
  EXPECT_THROW((void)usbl::io::read_fixes_csv(bad, "bad.csv"), usbl::core::InputError);
}
