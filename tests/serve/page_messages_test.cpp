#include <gtest/gtest.h>

#include <string>

#include "host/error.h"
#include "host/serve/page_messages.h"

namespace bc {
namespace {

std::string refusal(const std::string& text) {
  std::optional<std::int64_t> id;
  try {
    parse_page_message(text, id);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(PageMessages, AnEditCarriesItsIdAndMergePatch) {
  std::optional<std::int64_t> id;
  const PageMessage m = parse_page_message(R"({"type":"edit","id":7,"set":{"render":{"step":1}}})", id);
  ASSERT_TRUE(id);
  EXPECT_EQ(*id, 7);
  const auto* e = std::get_if<EditRequest>(&m.request);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->set["render"]["step"], 1);
}

TEST(PageMessages, QualityTakesDecibelsOrNull) {
  std::optional<std::int64_t> id;
  const PageMessage on = parse_page_message(R"({"type":"quality","psnr":35})", id);
  EXPECT_EQ(*std::get<QualityRequest>(on.request).psnr, 35);
  const PageMessage off = parse_page_message(R"({"type":"quality","psnr":null})", id);
  EXPECT_FALSE(std::get<QualityRequest>(off.request).psnr);
  EXPECT_NE(refusal(R"({"type":"quality","psnr":-3})").find("psnr"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"quality","psnr":"high"})").find("psnr"), std::string::npos);
}

TEST(PageMessages, MalformedOrUnknownMessagesAreRefusedNamingTheFault) {
  EXPECT_NE(refusal("{not json").find("not valid JSON"), std::string::npos);
  EXPECT_NE(refusal("[1,2]").find("JSON object"), std::string::npos);
  EXPECT_NE(refusal(R"({"id":1})").find("\"type\""), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"launch"})").find("unknown type"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"edit","set":{},"extra":1})").find("unknown key"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"edit","set":3})").find("\"set\""), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"reset_view","id":-1})").find("id"), std::string::npos);
  EXPECT_NE(refusal(std::string(200000, '[') + std::string(200000, ']')).find("not valid JSON"), std::string::npos);
  EXPECT_NE(refusal(std::string(kMaxPageMessageBytes + 1, ' ')).find("the limit"), std::string::npos);
}

TEST(PageMessages, AnErrorStillKnowsTheIdOfTheMessageItAnswers) {
  std::optional<std::int64_t> id;
  EXPECT_THROW(parse_page_message(R"({"type":"edit","id":41,"set":"x"})", id), Error);
  ASSERT_TRUE(id);
  EXPECT_EQ(*id, 41);
}

TEST(PageMessages, AnEditMayNotTouchTheVolumeOrImage) {
  const nlohmann::json doc{{"volume", {{"procedural", "marschner-lobb"}}}, {"camera", {{"fov_y", 30}}}};
  EXPECT_THROW(merge_scene_edit(doc, {{"volume", {{"file", "/etc/passwd"}}}}), Error);
  EXPECT_THROW(merge_scene_edit(doc, {{"image", {{"width", 100000}}}}), Error);
  const nlohmann::json merged = merge_scene_edit(doc, {{"camera", {{"fov_y", 40}}}, {"window", nullptr}});
  EXPECT_EQ(merged["camera"]["fov_y"], 40);
  EXPECT_EQ(merged["volume"], doc["volume"]);
}

}  // namespace
}  // namespace bc
