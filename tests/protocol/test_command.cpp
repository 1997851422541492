#include <gtest/gtest.h>

#include <string>

#include "accelcal/error.hpp"
#include "protocol/command.hpp"

namespace accelcal::protocol {
namespace {

// What parse_command says about `line`: its error message, or "accepted".
std::string message(const char* line) {
  try {
    parse_command(line);
  } catch (const Error& e) {
    return e.what();
  }
  return "accepted";
}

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
  c.watch = {true, false, kBinaryRecordV1};
  std::string line = format_command(c);
  line.pop_back();
  EXPECT_NE(line.find(R"("binary":true)"), std::string::npos) << line;  // a 1.5 daemon's word
  const Command back = parse_command(line);
  EXPECT_TRUE(back.watch.enable && back.watch.binary == kBinaryRecordV1 && !back.watch.raw);
  // Record version 2 (1.6): the records with the gyro.
  c.watch = {true, false, kBinaryRecordV2, kBinaryRecordV2};
  line = format_command(c);
  line.pop_back();
  const Command back2 = parse_command(line);
  EXPECT_EQ(back2.watch.binary, kBinaryRecordV2);
  EXPECT_EQ(back2.watch.shm, kBinaryRecordV2);
  EXPECT_EQ(parse_command(R"(?WATCH={"binary":1})").watch.binary, kBinaryRecordV1);
  EXPECT_EQ(parse_command(R"(?WATCH={"shm":false})").watch.shm, 0);
  for (const char* bad : {R"(?WATCH={"binary":3})", R"(?WATCH={"binary":-1})",
                          R"(?WATCH={"shm":"2"})", R"(?WATCH={"binary":1.5})"}) {
    try {
      (void)parse_command(bad);
      ADD_FAILURE() << bad << " was taken";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("must be true, false, 1 or 2"), std::string::npos)
          << e.what();
    }
  }
}

TEST(Command, LevelTakesItsStepAndRoundTrips) {
  using Step = LevelRequest::Step;
  EXPECT_EQ(parse_command("?LEVEL;").level.step, Step::kLevel);
  EXPECT_TRUE(is_control(CommandKind::kLevel));
  EXPECT_EQ(parse_command(R"(?LEVEL={"clear":true};)").level.step, Step::kClear);
  const Command heading = parse_command(R"(?LEVEL={"heading":"-y"};)");
  EXPECT_EQ(heading.level.step, Step::kHeading);
  EXPECT_EQ(heading.level.raised, RaisedAxis::kMinusY);
  for (const Command& c :
       {parse_command("?LEVEL;"), parse_command(R"(?LEVEL={"clear":true})"), heading}) {
    std::string line = format_command(c);
    line.pop_back();
    const Command back = parse_command(line);
    EXPECT_EQ(back.kind, CommandKind::kLevel);
    EXPECT_EQ(back.level.step, c.level.step);
    EXPECT_EQ(back.level.raised, c.level.raised);
  }
  EXPECT_NE(message(R"(?LEVEL={"heading":"z"})").find("?LEVEL field 'heading'"), std::string::npos);
  EXPECT_NE(message(R"(?LEVEL={"clear":1})").find("must be true or false"), std::string::npos);
  EXPECT_NE(message(R"(?LEVEL={"yaw":1})").find("unknown"), std::string::npos);
  EXPECT_NE(message(R"(?LEVEL={"clear":true,"heading":"+x"})").find("exclude"), std::string::npos);
  // WATCH tilt: sent only when asked (a 1.1 daemon refuses a field it does not know).
  Command watch;
  watch.kind = CommandKind::kWatch;
  watch.watch.enable = true;
  EXPECT_EQ(format_command(watch).find("tilt"), std::string::npos);
  watch.watch.tilt = true;
  std::string line = format_command(watch);
  line.pop_back();
  EXPECT_TRUE(parse_command(line).watch.tilt);
}

TEST(Command, HistoryAndRestoreRoundTripAndRestoreIsPrivileged) {
  EXPECT_EQ(parse_command("?HISTORY;").kind, CommandKind::kHistory);
  EXPECT_FALSE(is_control(CommandKind::kHistory));
  const Command r = parse_command(R"(?RESTORE={"number":3};)");
  EXPECT_EQ(r.kind, CommandKind::kRestore);
  EXPECT_EQ(r.restore_number, 3u);
  EXPECT_TRUE(is_control(CommandKind::kRestore));
  std::string line = format_command(r);
  EXPECT_EQ(line, "?RESTORE={\"number\":3};\n");
  line.pop_back();
  EXPECT_EQ(parse_command(line).restore_number, 3u);
}

TEST(Command, RestoreNeedsAWholeEntryNumberFromOne) {
  EXPECT_NE(message("?RESTORE;").find("needs the entry"), std::string::npos);
  EXPECT_NE(message(R"(?RESTORE={"number":0})").find("from 1"), std::string::npos);
  EXPECT_NE(message(R"(?RESTORE={"number":-2})").find("from 1"), std::string::npos);
  EXPECT_NE(message(R"(?RESTORE={"number":1.5})").find("from 1"), std::string::npos);
  EXPECT_NE(message(R"(?RESTORE={"number":"1"})").find("from 1"), std::string::npos);
  EXPECT_NE(message(R"(?RESTORE={"number":1e400})").find("?RESTORE"), std::string::npos);
  EXPECT_NE(message(R"(?RESTORE={})").find("'number': missing"), std::string::npos);
  EXPECT_NE(message(R"(?RESTORE={"numbr":1})").find("unknown"), std::string::npos);
  EXPECT_NE(message("?HISTORY={}").find("takes no argument"), std::string::npos);
}

TEST(Command, MistakesNameTheColumn) {
  EXPECT_NE(message("STATUS;").find("column 1"), std::string::npos);
  EXPECT_NE(message("?STATS;").find("unknown command \"STATS\""), std::string::npos);
  EXPECT_NE(message("?POLL=1;").find("takes no argument"), std::string::npos);
  EXPECT_NE(message(R"(?WATCH={"raw":1})").find("must be true or false"), std::string::npos);
  EXPECT_NE(message(R"(?WATCH={"rwa":true})").find("unknown"), std::string::npos);
  EXPECT_NE(message("?WATCH={oops").find("malformed JSON"), std::string::npos);
}

// nlohmann reports 1e400 as out_of_range, not parse_error: it used to escape the parser and stop
// the daemon ("critical: internal error"). It must be the project's own error, with a column.
TEST(Command, WatchWithANumberNoDoubleHoldsIsAnErrorWithItsColumn) {
  for (const char* line : {R"(?WATCH={"enable":1e400};)", R"(?WATCH={"enable":-1e400};)",
                           R"(?WATCH={"raw":true,"enable":1E+999};)"}) {
    try {
      parse_command(line);
      ADD_FAILURE() << "accepted " << line;
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("malformed JSON in ?WATCH"), std::string::npos) << what;
      EXPECT_NE(what.find("overflow"), std::string::npos) << what;
      EXPECT_EQ(what.rfind("column ", 0), 0u) << what;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "escaped as a foreign exception: " << e.what();
    }
  }
  // A huge integer is no bool either: refused as such, not wrapped.
  EXPECT_THROW(parse_command(R"(?WATCH={"enable":18446744073709551616};)"), Error);
}

}  // namespace
}  // namespace accelcal::protocol
