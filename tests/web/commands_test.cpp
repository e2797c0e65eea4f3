// Dashboard command validation: every refusal names what was wrong; accepted
// commands carry the ScenarioControl the node will publish.
#include <gtest/gtest.h>

#include "heed/core/config.hpp"
#include "heed/web/commands.hpp"

using namespace heed;
using web::validate_request;

namespace {
web::CommandRules rules(const config::Config* config = nullptr) {
  web::CommandRules r;
  r.token = "secret";
  r.scenarios = {"pick_and_give", "handover"};
  r.config = config;
  return r;
}
std::string reason(std::string_view text, const web::CommandRules& r = rules()) {
  return validate_request(text, r).reason;
}
}  // namespace

TEST(Commands, MalformedAndUnknownMessagesAreRefused) {
  EXPECT_EQ(reason("{not json"), "malformed JSON");
  EXPECT_EQ(reason("[1]"), "expected a JSON object");
  EXPECT_NE(reason(R"({"token":"secret"})").find("missing \"type\""), std::string::npos);
  EXPECT_NE(reason(R"({"type":"dance","token":"secret"})").find("unknown message type"), std::string::npos);
  EXPECT_NE(reason(R"({"type":"command","token":"secret","command":"Fly"})").find("unknown command \"Fly\""),
            std::string::npos);
}

TEST(Commands, TokenIsRequiredAndChecked) {
  EXPECT_EQ(reason(R"({"type":"command","command":"Start"})"), "a token is required");
  EXPECT_EQ(reason(R"({"type":"command","token":"","command":"Start"})"), "a token is required");
  EXPECT_EQ(reason(R"({"type":"command","token":"secreT","command":"Start"})"), "wrong token");
  EXPECT_EQ(reason(R"({"type":"command","token":"secret!","command":"Start"})"), "wrong token");
  auto no_token = rules();
  no_token.token.clear();
  EXPECT_NE(reason(R"({"type":"command","token":"","command":"Start"})", no_token).find("disabled"),
            std::string::npos);
}

TEST(Commands, AcceptedCommandsCarryTheControlAndEchoTheId) {
  const auto r = validate_request(R"({"type":"command","id":42,"token":"secret","command":"load","argument":"handover"})",
                                  rules());
  ASSERT_TRUE(r.request) << r.reason;
  EXPECT_EQ(r.request->control.command, msg::ScenarioCommand::Load);
  EXPECT_EQ(r.request->control.argument, "handover");
  EXPECT_EQ(r.client_id_json, "42");
  EXPECT_NE(web::accepted_reply(r.client_id_json, 7).find(R"("command_id":7)"), std::string::npos);
  EXPECT_EQ(web::refused_reply("\"a\"", "no"), R"({"id":"a","ok":false,"reason":"no","type":"reply"})");
  const auto rec = validate_request(R"({"type":"record","token":"secret","action":"stop"})", rules());
  ASSERT_TRUE(rec.request);
  EXPECT_EQ(rec.request->kind, web::RequestKind::RecordStop);
}

TEST(Commands, ArgumentsAreValidatedPerCommand) {
  auto cmd = [](std::string c, std::string a) {
    return reason(R"({"type":"command","token":"secret","command":")" + c + R"(","argument":)" + a + "}");
  };
  EXPECT_NE(cmd("Load", "\"moon\"").find("expected one of pick_and_give, handover"), std::string::npos);
  EXPECT_EQ(cmd("SetSpeed", "\"0.5\""), "");
  EXPECT_EQ(cmd("SetSpeed", "2"), "");
  EXPECT_NE(cmd("SetSpeed", "\"0\"").find("expected a number in [0.01, 100]"), std::string::npos);
  EXPECT_NE(cmd("SetSpeed", "\"fast\"").find("SetSpeed"), std::string::npos);
  EXPECT_EQ(cmd("InjectEvent", R"("{\"kind\":\"look_away\",\"human\":\"h1\"}")"), "");
  EXPECT_EQ(cmd("InjectEvent", R"({"kind":"walk_in"})"), "");
  EXPECT_NE(cmd("InjectEvent", R"("{\"kind\":\"explode\"}")").find("kind \"explode\" is unknown"), std::string::npos);
  EXPECT_NE(cmd("InjectEvent", R"("look away")").find("JSON object"), std::string::npos);
  EXPECT_NE(cmd("SetParameter", R"("beta")").find("expected key=value"), std::string::npos);
  EXPECT_NE(cmd("SetParameter", R"("no.such.key=1")").find("not a registered parameter"), std::string::npos);
  EXPECT_NE(cmd("SetParameter", R"("clock.physics_step_s=0.002")").find("cannot be changed while running"),
            std::string::npos);
  EXPECT_NE(cmd("SetParameter", "[1]").find("argument must be a string"), std::string::npos);
}

TEST(Commands, ParameterValuesAreCheckedByTheRegistry) {
  const auto config = config::Config::load_default();
  const auto r = rules(&config);
  auto set = [&](std::string a) {
    return reason(R"({"type":"command","token":"secret","command":"SetParameter","argument":")" + a + "\"}", r);
  };
  EXPECT_EQ(set("clock.real_time_factor=0.5"), "");
  const auto bad = set("clock.real_time_factor=1000");
  EXPECT_NE(bad.find("clock.real_time_factor"), std::string::npos) << bad;
  EXPECT_NE(bad.find("1000"), std::string::npos) << bad;
}
