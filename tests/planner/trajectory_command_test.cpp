// `heed trajectory`: exit codes and messages for good and bad arguments.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "heed/planner/commands.hpp"

namespace heed::planner {
namespace {

int run(std::vector<std::string> args, std::string* out = nullptr, std::string* err = nullptr) {
  args.insert(args.begin(), "trajectory");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  const int code = trajectory_main(static_cast<int>(argv.size()), argv.data());
  const std::string o = ::testing::internal::GetCapturedStdout();
  const std::string e = ::testing::internal::GetCapturedStderr();
  if (out) *out = o;
  if (err) *err = e;
  return code;
}

TEST(TrajectoryCommand, PrintsTheDurationOfAValidMove) {
  std::string out;
  EXPECT_EQ(run({"--from", "0", "--to", "1", "--vmax", "1", "--amax", "2", "--jmax", "10"}, &out), 0);
  EXPECT_EQ(out, "1.7\n");  // 1 s cruise distance + a 0.7 s double-S ramp
}

TEST(TrajectoryCommand, PrintsCsvAndJsonSamples) {
  std::string out;
  EXPECT_EQ(run({"--from=0,0", "--to=1,1", "--via", "0.5,0.8", "--period", "0.1", "--csv"}, &out), 0);
  EXPECT_EQ(out.substr(0, out.find('\n')), "t,q0,q1,v0,v1,a0,a1,j0,j1");
  EXPECT_EQ(run({"--from=0", "--to=1", "--json"}, &out), 0);
  EXPECT_EQ(out.rfind("{\"duration_s\":", 0), 0u);
}

TEST(TrajectoryCommand, BadArgumentsAreNamed) {
  std::string err;
  EXPECT_EQ(run({"--from", "0,x", "--to", "1,1"}, nullptr, &err), 2);
  EXPECT_NE(err.find("--from '0,x': item 2 ('x') is not a number"), std::string::npos) << err;
  EXPECT_EQ(run({"--from", "0,0", "--to", "1"}, nullptr, &err), 2);
  EXPECT_NE(err.find("--to has 1 values, --from has 2"), std::string::npos) << err;
  EXPECT_EQ(run({"--from", "0", "--to", "1", "--jmax", "-3"}, nullptr, &err), 2);
  EXPECT_NE(err.find("--jmax"), std::string::npos) << err;
  EXPECT_EQ(run({"--to", "1"}, nullptr, &err), 2);
  EXPECT_NE(err.find("--from is required"), std::string::npos) << err;
  EXPECT_EQ(run({"--from", "0", "--to", "1", "--bogus"}, nullptr, &err), 2);
  EXPECT_NE(err.find("The following argument was not expected: --bogus"), std::string::npos) << err;
  EXPECT_EQ(run({"--from", "0", "--to", "1", "--period", "0"}, nullptr, &err), 2);
  EXPECT_NE(err.find("--period"), std::string::npos) << err;
  EXPECT_EQ(run({"--from", "0", "--to", "1", "--json", "--csv"}, nullptr, &err), 2);
  EXPECT_NE(err.find("--json excludes --csv"), std::string::npos) << err;
}

TEST(TrajectoryCommand, HelpDescribesEveryOptionWithItsUnit) {
  std::string out;
  EXPECT_EQ(run({"--help"}, &out), 0);
  for (const char* text : {"--from", "--to", "--via", "--vmax", "rad/s", "--amax", "rad/s^2", "--jmax", "rad/s^3",
                           "--period", "default: 0.01", "--json", "--csv", "Exit status"})
    EXPECT_NE(out.find(text), std::string::npos) << text << " missing from:\n" << out;
}

}  // namespace
}  // namespace heed::planner
