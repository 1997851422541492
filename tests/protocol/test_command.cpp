#include <gtest/gtest.h>

#include "accelcal/error.hpp"
#include "protocol/command.hpp"

namespace accelcal::protocol {
namespace {

TEST(Command, ParsesEveryCommandWithOrWithoutSemicolon) {
  EXPECT_EQ(parse_command("?POLL;").kind, CommandKind::kPoll);
  EXPECT_EQ(parse_command("?STATUS").kind, CommandKind::kStatus);
  EXPECT_EQ(parse_command("?CALIBRATE;\r").kind, CommandKind::kCalibrate);
  EXPECT_EQ(parse_command("?FINISH;").kind, CommandKind::kFinish);
  EXPECT_EQ(parse_command("?CANCEL;").kind, CommandKind::kCancel);
  EXPECT_EQ(parse_command("?CALIBRATION;").kind, CommandKind::kCalibration);
  EXPECT_TRUE(is_control(CommandKind::kCancel));
  EXPECT_FALSE(is_control(CommandKind::kCalibration));
}

TEST(Command, WatchTakesItsJsonAndKeepsDefaults) {
  const Command all = parse_command(R"(?WATCH={"enable":true,"raw":true,"binary":false};)");
  EXPECT_TRUE(all.watch.enable && all.watch.raw && !all.watch.binary);
  const Command bare = parse_command("?WATCH;");
  EXPECT_TRUE(bare.watch.enable);
  EXPECT_FALSE(bare.watch.raw);
  const Command off = parse_command(R"(?WATCH={"enable":false})");
  EXPECT_FALSE(off.watch.enable);
  // What a client sends is what the daemon parses.
  Command c;
  c.kind = CommandKind::kWatch;
  c.watch = {true, false, true};
  std::string line = format_command(c);
  line.pop_back();
  const Command back = parse_command(line);
  EXPECT_TRUE(back.watch.enable && back.watch.binary && !back.watch.raw);
}

TEST(Command, MistakesNameTheColumn) {
  auto message = [](const char* line) {
    try {
      parse_command(line);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("STATUS;").find("column 1"), std::string::npos);
  EXPECT_NE(message("?STATS;").find("unknown command \"STATS\""), std::string::npos);
  EXPECT_NE(message("?POLL=1;").find("takes no argument"), std::string::npos);
  EXPECT_NE(message(R"(?WATCH={"raw":1})").find("must be true or false"), std::string::npos);
  EXPECT_NE(message(R"(?WATCH={"rwa":true})").find("unknown"), std::string::npos);
  EXPECT_NE(message("?WATCH={oops").find("malformed JSON"), std::string::npos);
}

}  // namespace
}  // namespace accelcal::protocol
