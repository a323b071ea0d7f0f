#include <gtest/gtest.h>

#include "host/protocol/scene_message.h"
#include "tests/serve/serve_fixture.h"

namespace bc {
namespace {

using nlohmann::json;
using test::LiveSession;

TEST(ViewSession, TheFinalFrameEqualsTheInProcessRenderOfTheSavedScene) {
  LiveSession live(test::viewer_scene());
  ASSERT_EQ(live.edit(live.orbit(40))["type"], "ack");
  ASSERT_TRUE(live.session->wait_for_exact(90));
  const auto shown = live.session->shown();
  ASSERT_TRUE(shown && shown->exact);
  const Scene saved = parse_scene(live.session->scene_document(), "saved scene", "/");
  const Image expected = test::render_in_process(saved);
  EXPECT_LE(test::max_difference(shown->image, expected), 1e-6f);
}

TEST(ViewSession, EachChangeIsShownCoarseFirstThenExact) {
  LiveSession live(test::viewer_scene(), 2, 0.002);  // a budget the exact frame cannot meet
  ASSERT_TRUE(live.session->wait_for_exact(90));     // the model has measured an exact frame
  const json ack = live.edit(live.orbit(25));
  const std::uint64_t v = ack["version"];
  ASSERT_TRUE(live.session->wait_for_exact(90));
  std::vector<json> frames;
  for (const json& m : live.heard.all())
    if (m["type"] == "frame" && m["version"] == v) frames.push_back(m);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0]["kind"], "coarse");
  EXPECT_LT(frames[0]["width"].get<int>(), 96);
  EXPECT_EQ(frames[1]["kind"], "exact");
  EXPECT_EQ(frames[1]["width"], 96);
  EXPECT_EQ(frames[1]["height"], 80);
}

// The seconds from an edit's ack to its exact frame on the listener.
double seconds_to_exact(LiveSession& live, const json& ack) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint64_t v = ack["version"];
  EXPECT_TRUE(live.heard.wait_for(
      [v](const json& m) { return m["type"] == "frame" && m["kind"] == "exact" && m["version"] == v; }, 90));
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

TEST(ViewSession, AnIsolatedChangeGetsItsExactFrameWithoutWaitingToSettle) {
  constexpr double kSettle = 4;                               // far longer than a frame of this scene takes
  LiveSession live(test::viewer_scene(), 2, 0.002, kSettle);  // a budget that always asks for a coarse frame
  ASSERT_TRUE(live.session->wait_for_exact(90));
  EXPECT_LT(seconds_to_exact(live, live.edit(live.orbit(20))), kSettle / 2);
}

TEST(ViewSession, AChangeFollowingAnotherWaitsForTheViewToSettle) {
  constexpr double kSettle = 1.5;
  LiveSession live(test::viewer_scene(), 2, 0.002, kSettle);
  ASSERT_TRUE(live.session->wait_for_exact(90));
  live.edit(live.orbit(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // within a drag's stream gap
  EXPECT_GE(seconds_to_exact(live, live.edit(live.orbit(20), 2)), kSettle - 0.06);
}

TEST(ViewSession, AChangeSupersedesTheExactFrameInFlightAndItsLateTilesAreDropped) {
  // A longer exact frame: a change arrives while its bricks are on the agents. An agent drops a
  // cancelled job, even a running one, so a tile comes back late only when it was done before the
  // cancel reached its agent: a race, tried again until one does.
  LiveSession live(test::viewer_scene(384, 320, 0.05));
  std::uint64_t version = live.session->version();
  int late = 0, superseded = 0;
  for (int attempt = 1; attempt <= 8 && late == 0; ++attempt) {
    ASSERT_TRUE(live.heard.wait_for([version](const json& m) {
      return m["type"] == "progress" && m["kind"] == "exact" && m["version"] == version && m["done"] > 0;
    }));
    const std::size_t before = live.session->records().size();
    version = live.edit(live.orbit(30 * attempt), attempt)["version"];
    ASSERT_TRUE(live.session->wait_for_exact(120));
    const auto records = live.session->records();
    bool after_superseded = false;
    for (std::size_t i = before; i < records.size(); ++i) {
      if (after_superseded) late += records[i].late_results;
      if (records[i].exact && records[i].superseded) after_superseded = true, ++superseded;
    }
    if (late == 0) version = live.edit(live.orbit(30 * attempt + 1), 100 + attempt)["version"];
  }
  EXPECT_GT(superseded, 0);
  EXPECT_GT(late, 0) << "the superseded frames' finished jobs came back and were dropped";
  // None of those tiles reached the image.
  const auto shown = live.session->shown();
  EXPECT_EQ(shown->version, version);
  const Scene saved = parse_scene(live.session->scene_document(), "saved scene", "/");
  EXPECT_LE(test::max_difference(shown->image, test::render_in_process(saved)), 1e-6f);
}

TEST(ViewSession, ABurstOfAHundredChangesCompletesAtMostOneStaleFrame) {
  // Frames far slower than the burst: the budget makes a coarse frame some 200 ms. The session
  // may start a frame for a version the burst has already passed, and an exact one gives way
  // within milliseconds, so on a loaded machine a slow burst can see a few started and dropped;
  // but at most one stale frame runs to the end, and nothing like one frame per change.
  LiveSession live(test::viewer_scene(384, 320, 0.1), 2, 0.2);
  ASSERT_TRUE(live.session->wait_for_exact(90));
  const std::size_t before = live.session->records().size();
  std::vector<std::string> burst;
  for (int i = 1; i <= 100; ++i)
    burst.push_back(json{{"type", "edit"}, {"id", i}, {"set", live.orbit(i * 0.5)}}.dump());
  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t last = 0;
  for (const std::string& m : burst) last = live.session->receive(m)["version"];
  const double burst_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(live.session->wait_for_exact(90));
  ASSERT_EQ(live.session->version(), last);
  const auto records = live.session->records();
  int stale = 0, stale_completed = 0;
  for (std::size_t i = before; i < records.size(); ++i) {
    if (records[i].version == last) continue;
    ++stale;
    stale_completed += !records[i].superseded;
  }
  EXPECT_LE(stale_completed, 1) << "the burst took " << burst_ms << " ms";
  EXPECT_LE(stale, 5) << "the burst took " << burst_ms << " ms";
  EXPECT_EQ(live.session->shown()->version, last);
}

TEST(ViewSession, BadMessagesAreAnsweredWithTheirFaultAndChangeNothing) {
  LiveSession live(test::viewer_scene());
  ASSERT_TRUE(live.session->wait_for_exact(90));
  const std::uint64_t version = live.session->version();
  const json scene = live.session->scene_document();
  json thousands = json::array();
  for (int i = 0; i < 1000000; ++i) thousands.push_back({i / 1e6, 0, 0, 0, 0});
  const std::vector<std::pair<std::string, std::string>> bad{
      {R"({"type":"edit","id":1,"set":{"render":{"step":0}}})", "render.step"},
      {R"({"type":"edit","id":2,"set":{"camera":{"eye":[1e999,0,0]}}})", "not valid JSON"},  // no NaN or Inf in JSON
      {R"({"type":"edit","id":3,"set":{"window":[5,1]}})", "window"},
      {json{{"type", "edit"}, {"id", 4}, {"set", {{"transfer_function", {{"points", thousands}}}}}}.dump(), "limit"},
      {R"({"type":"edit","id":5,"set":{"render":{"stepp":1}}})", "stepp"},
      {R"({"type":"edit","id":6,"set":{"volume":{"file":"/etc/shadow"}}})", "volume"},
      {R"({"type":"edit","id":7,"set":{"render":{"step":1e-12}}})", "samples"},
      {R"({"type":"edit","id":8,"set":{"camera":{"eye":[24,24,24]}}})", "camera"},
      {"\x01\xff garbage", "not valid JSON"},
      {R"({"type":"quality","id":9,"psnr":1e9})", "psnr"},
  };
  for (const auto& [text, fault] : bad) {
    const json answer = live.session->receive(text);
    EXPECT_EQ(answer["type"], "error") << text.substr(0, 80);
    EXPECT_NE(answer.value("message", "").find(fault), std::string::npos) << answer.dump().substr(0, 300);
  }
  EXPECT_EQ(live.session->version(), version);
  EXPECT_EQ(live.session->scene_document(), scene);
  // The session and its agents are still up: a good change is rendered exactly.
  EXPECT_EQ(live.edit(live.orbit(10))["type"], "ack");
  ASSERT_TRUE(live.session->wait_for_exact(90));
  EXPECT_TRUE(live.session->shown()->exact);
}

TEST(ViewSession, ResetViewReturnsToTheStartingCamera) {
  LiveSession live(test::viewer_scene());
  live.edit(live.orbit(90));
  const json ack = live.session->receive(R"({"type":"reset_view","id":3})");
  EXPECT_EQ(ack["type"], "ack");
  EXPECT_EQ(ack["id"], 3);
  EXPECT_EQ(live.session->scene_document()["camera"], scene_document(live.scene)["camera"]);
}

}  // namespace
}  // namespace bc
