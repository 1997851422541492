// The daemon's kept holds (io::HoldStore, holds.json): round trip, the bound, a corrupt file
// moved aside with the field named, a missing or NaN temperature named in the error.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "common/temp_dir.hpp"
#include "io/format_error.hpp"
#include "io/hold_store.hpp"

namespace accelcal::io {
namespace {

namespace fs = std::filesystem;

KeptHold hold(int n) {
  KeptHold k;
  k.hold.mean = Eigen::Vector3d(0.01 * n, -0.5, 0.866 + 1e-7 * n);
  k.hold.variance = Eigen::Vector3d(1.2e-5, 1.3e-5, 1.9e-5 + 1e-9 * n);
  k.hold.samples = 300 + static_cast<std::size_t>(n);
  k.hold.segments = 1;
  k.hold.temp_c = 20.0 + 0.125 * n;
  k.time_utc = "2026-12-21T16:" + std::to_string(10 + n % 50) + ":00Z";
  return k;
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

TEST(HoldStore, NothingKeptLoadsEmptyWithoutError) {
  test::TempDir dir;
  const HoldLoadResult r = HoldStore(dir.path()).load();
  EXPECT_TRUE(r.holds.empty());
  EXPECT_TRUE(r.error.empty());
}

TEST(HoldStore, RoundTripKeepsEveryField) {
  test::TempDir dir;
  HoldStore store(dir.path());
  std::vector<KeptHold> holds{hold(1), hold(2), hold(3)};
  store.save(holds);
  const HoldLoadResult r = store.load();
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(r.holds.size(), holds.size());
  for (std::size_t i = 0; i < holds.size(); ++i) {
    EXPECT_EQ(r.holds[i].hold.mean, holds[i].hold.mean);  // exact: JSON keeps doubles
    EXPECT_EQ(r.holds[i].hold.variance, holds[i].hold.variance);
    EXPECT_EQ(r.holds[i].hold.samples, holds[i].hold.samples);
    EXPECT_EQ(r.holds[i].hold.temp_c, holds[i].hold.temp_c);
    EXPECT_EQ(r.holds[i].time_utc, holds[i].time_utc);
  }
  EXPECT_NE(read(store.path()).find("\"version\": 1"), std::string::npos);
}

TEST(HoldStore, KeepsOnlyTheNewestUpToTheBound) {
  test::TempDir dir;
  HoldStore store(dir.path());
  std::vector<KeptHold> holds;
  const int n = static_cast<int>(HoldStore::kMaxKeptHolds) + 10;
  for (int i = 0; i < n; ++i)
    holds.push_back(hold(i));
  store.save(holds);
  const HoldLoadResult r = store.load();
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(r.holds.size(), HoldStore::kMaxKeptHolds);
  EXPECT_EQ(r.holds.front().hold.samples, holds[10].hold.samples);  // the 10 oldest went
  EXPECT_EQ(r.holds.back().hold.samples, holds.back().hold.samples);
}

TEST(HoldStore, ACorruptFileIsMovedAsideAndNamed) {
  test::TempDir dir;
  HoldStore store(dir.path());
  store.save({hold(1)});
  std::string text = read(store.path());
  text.resize(text.size() / 2);  // a torn write by something else
  write(store.path(), text);
  const HoldLoadResult r = store.load();
  EXPECT_TRUE(r.holds.empty());
  EXPECT_NE(r.error.find(store.path().string()), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("moved aside"), std::string::npos) << r.error;
  ASSERT_FALSE(r.moved_aside_to.empty());
  EXPECT_TRUE(fs::exists(r.moved_aside_to));
  EXPECT_EQ(read(r.moved_aside_to), text);  // kept for a post-mortem, unchanged
  EXPECT_FALSE(fs::exists(store.path()));
  // And the store works on: the next save and load are clean.
  store.save({hold(2)});
  EXPECT_EQ(store.load().holds.size(), 1u);
}

std::string with_temperature(const std::string& replacement) {
  std::string text = holds_to_text({hold(0), hold(1)});
  const std::string field = "\"temp_c\": 20.125";
  const auto at = text.find(field);
  EXPECT_NE(at, std::string::npos) << text;
  text.replace(at, field.size(), replacement);
  return text;
}

TEST(HoldStore, AMissingTemperatureIsNamed) {
  try {
    holds_from_text(with_temperature("\"temp\": 20.125"), "holds.json");
    FAIL() << "accepted a hold without temp_c";
  } catch (const FormatError& e) {
    EXPECT_EQ(e.field(), "'holds'[1].'temp_c'") << e.what();
    EXPECT_NE(std::string(e.what()).find("holds.json"), std::string::npos) << e.what();
  }
}

TEST(HoldStore, ANullOrOutOfRangeTemperatureIsNamed) {
  for (const char* bad : {"\"temp_c\": null", "\"temp_c\": 150.0", "\"temp_c\": \"warm\""}) {
    try {
      holds_from_text(with_temperature(bad), "holds.json");
      FAIL() << "accepted " << bad;
    } catch (const FormatError& e) {
      EXPECT_EQ(e.field(), "'holds'[1].'temp_c'") << bad << ": " << e.what();
    }
  }
}

TEST(HoldStore, ANaNTemperatureIsRefusedAtItsPlace) {
  // JSON has no NaN: a writer that printed one leaves a syntax error at the value.
  try {
    holds_from_text(with_temperature("\"temp_c\": NaN"), "holds.json");
    FAIL() << "accepted NaN";
  } catch (const FormatError& e) {
    EXPECT_GT(e.line(), 0u) << e.what();
  }
  // And a hold with a NaN temperature is never written.
  KeptHold k = hold(1);
  k.hold.temp_c = std::nan("");
  test::TempDir dir;
  EXPECT_THROW(HoldStore(dir.path()).save({k}), Error);
  EXPECT_FALSE(fs::exists(HoldStore(dir.path()).path()));
}

TEST(HoldStore, AFileOfAnotherVersionIsMovedAside) {
  test::TempDir dir;
  HoldStore store(dir.path());
  std::string text = holds_to_text({hold(1)});
  text.replace(text.find("\"version\": 1"), 12, "\"version\": 7");
  write(store.path(), text);
  const HoldLoadResult r = store.load();
  EXPECT_NE(r.error.find("'version'"), std::string::npos) << r.error;
  EXPECT_TRUE(fs::exists(r.moved_aside_to));
}

}  // namespace
}  // namespace accelcal::io
