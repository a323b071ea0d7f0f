// Unit tests of the Scheduler driven by hand: each pins one rule of contract §6-7 or one of the
// beyond-paper policies.
#include <gtest/gtest.h>

#include <algorithm>

#include "scheduler/scheduler.h"

namespace bc::sched {
namespace {

using K = Decision::Kind;

struct Driver {
  Driver(GridShape g, Viewpoint v, const std::string& policy, SchedulerConfig base = {})
      : dag(g, v), sched(dag, [&] {
          base.policy = parse_policy(policy);
          return base;
        }()) {}
  std::vector<Decision> on(double t, const Event& e) {
    std::vector<Decision> out;
    sched.handle(t, e, out);
    return out;
  }
  std::vector<Decision> tick(double t) {
    std::vector<Decision> out;
    sched.tick(t, out);
    return out;
  }
  // Carry out composite decisions at once, collecting what follows.
  std::vector<Decision> complete(double t, std::vector<Decision> ds) {
    std::vector<Decision> all;
    for (std::size_t i = 0; i < ds.size(); ++i) {
      all.push_back(ds[i]);
      if (ds[i].kind == K::kComposite)
        for (const Decision& d : on(t, Event::composited(ds[i].brick))) ds.push_back(d);
    }
    return all;
  }
  VisibilityDag dag;
  Scheduler sched;
};

std::vector<BrickId> sent(const std::vector<Decision>& ds, CopyKind kind = CopyKind::kPrimary) {
  std::vector<BrickId> out;
  for (const Decision& d : ds)
    if (d.kind == K::kSend && d.copy == kind) out.push_back(d.brick);
  return out;
}

bool has(const std::vector<Decision>& ds, K kind, BrickId b) {
  return std::any_of(ds.begin(), ds.end(), [&](const Decision& d) { return d.kind == kind && d.brick == b; });
}

const Viewpoint kCorner{false, {-1, -1, -1}, {0, 0, 1}};  // levels are i + j + k

TEST(Scheduler, DynamicSendsOnlyBricksWithFlagZeroAndCompositesWhenCombinable) {
  Driver d({{3, 1, 1}}, kCorner, "dynamic");
  auto ds = d.on(0, Event::joined(0, 1));
  d.on(0, Event::joined(1, 1));
  EXPECT_EQ(sent(ds), std::vector<BrickId>{0});
  ds = d.on(1, Event::result(0, 0));
  EXPECT_TRUE(has(ds, K::kComposite, 0));
  EXPECT_TRUE(sent(ds).empty()) << "brick 1 is still obscured until 0 is composited";
  ds = d.on(1, Event::composited(0));
  EXPECT_EQ(sent(ds), std::vector<BrickId>{1});
}

TEST(Scheduler, ResultOfAnObscuredBrickIsHeldUntilItsFrontNeighbourIsComposited) {
  Driver d({{2, 1, 1}}, kCorner, "dynamic-eh");
  d.on(0, Event::joined(0, 1));
  const auto ds = d.on(0, Event::joined(1, 1));
  EXPECT_EQ(sent(ds), std::vector<BrickId>{1}) << "EH: no count-0 brick left, so the count-1 brick goes";
  auto r = d.on(1, Event::result(1, 1));
  EXPECT_FALSE(has(r, K::kComposite, 1));
  EXPECT_EQ(d.sched.state(1), BrickState::kHeld);
  r = d.complete(2, d.on(2, Event::result(0, 0)));
  EXPECT_TRUE(has(r, K::kComposite, 0));
  EXPECT_TRUE(has(r, K::kComposite, 1));
  EXPECT_TRUE(d.sched.done());
}

TEST(Scheduler, SequentialWaitsForTheWholeLowerLevelWhereDynamicDoesNot) {
  // 3x3 from a corner (the paper's Fig. 3): once (0,0) and (1,0) are composited, (2,0) is
  // combinable, but sequential must wait for (0,1) of level 1 as well.
  for (const std::string policy : {"sequential", "dynamic"}) {
    Driver d({{3, 3, 1}}, kCorner, policy);
    d.on(0, Event::joined(0, 1));
    d.complete(1, d.on(1, Event::result(0, 0)));  // sends 1 and 3 (level 1) to agents 0 and 1
    d.on(1, Event::joined(1, 1));
    d.on(1, Event::joined(2, 1));
    auto ds = d.complete(2, d.on(2, Event::result(1, 0)));  // (1,0) done; (0,1) still out
    const bool sent_2 = !sent(ds).empty() && std::find(sent(ds).begin(), sent(ds).end(), 2) != sent(ds).end();
    EXPECT_EQ(sent_2, policy == "dynamic") << policy;
  }
}

TEST(Scheduler, DynamicEhSendsCountOneBricksOnlyWhenNoCountZeroBrickIsLeft) {
  // 3x3 from a corner: brick 0 has count 0; bricks 1, 2, 3, 6 have count 1; the rest 2.
  Driver d({{3, 3, 1}}, kCorner, "dynamic-eh");
  std::vector<BrickId> order;
  for (AgentId a = 0; a < 6; ++a)
    for (BrickId b : sent(d.on(0, Event::joined(a, 1)))) order.push_back(b);
  ASSERT_EQ(order.size(), 5u);
  EXPECT_EQ(order[0], 0);
  std::vector<BrickId> rest(order.begin() + 1, order.end());
  std::sort(rest.begin(), rest.end());
  EXPECT_EQ(rest, (std::vector<BrickId>{1, 2, 3, 6}));
}

TEST(Scheduler, SpeculationReservesTheBudgetAtSendSoEveryTileThatComesBackIsHeld) {
  SchedulerConfig c;
  c.tile_bytes.assign(8, 100);
  c.held_budget_bytes = 250;  // two tiles
  Driver d({{8, 1, 1}}, kCorner, "speculative", c);
  std::vector<Decision> all;
  for (AgentId a = 0; a < 8; ++a)
    for (const auto& x : d.on(0, Event::joined(a, 1))) all.push_back(x);
  // Every copy is due back at t = 1, as are its front neighbours: a tie may go either way,
  // so each speculative copy reserves, and only two fit the budget.
  ASSERT_EQ(sent(all), (std::vector<BrickId>{0, 1, 2}));
  EXPECT_EQ(d.sched.reserved_bytes(), 200u);
  int drops = 0;
  for (BrickId b : {2, 1}) {  // against the order: both come back before brick 0
    for (const auto& x : d.on(1, Event::result(b, b))) drops += x.kind == K::kDrop;
    EXPECT_LE(d.sched.held_bytes(), 250u);
  }
  EXPECT_EQ(drops, 0);
  EXPECT_EQ(d.sched.held_tiles(), 2);
  EXPECT_EQ(d.sched.drop_count(), 0);
}

TEST(Scheduler, SpeculativeCopyIsReservedAsSoonAsItsFrontNeighbourFallsBehind) {
  // Orthographic along +x: three independent chains 0->1, 2->3, 4->5.
  SchedulerConfig c;
  c.tile_bytes.assign(6, 100);
  c.held_budget_bytes = 100;  // one tile
  Driver d({{2, 3, 1}}, Viewpoint{true, {0, 0, 0}, {1, 0, 0}}, "speculative:speed_aware=false", c);
  d.on(0, Event::joined(0, 1));
  d.on(0, Event::joined(1, 1));
  d.on(0, Event::joined(2, 1));  // bricks 0, 2, 4: back at t = 1
  const auto spec = d.on(0, Event::joined(3, 3));
  ASSERT_EQ(sent(spec).size(), 1u);
  const BrickId b = sent(spec)[0];  // back at t = 3, after its front neighbour: not reserved
  EXPECT_EQ(d.sched.reserved_bytes(), 0u);
  for (BrickId head : {0, 2, 4})  // the other chains go on; the median is 1 s
    if (head != b - 1) d.complete(1, d.on(1, Event::result(head, head / 2)));
  // The front neighbour of b, due at t = 1, is still out at 2.5: expected no earlier than 3.5,
  // after b's own return at 3, so b's tile is now expected to be held and is reserved.
  d.tick(2.5);
  EXPECT_EQ(d.sched.reserved_bytes(), 100u);
  const auto back = d.on(3, Event::result(b, 3));
  EXPECT_FALSE(has(back, K::kDrop, b));
  EXPECT_EQ(d.sched.state(b), BrickState::kHeld);
}

TEST(Scheduler, AgentThatJoinsPausedGetsNoJobUntilItResumes) {
  Driver d({{1, 1, 1}}, kCorner, "combined");
  EXPECT_TRUE(d.on(0, Event::joined(0, 1, /*paused=*/true)).empty());
  const auto ds = d.on(5, Event::resumed(0));
  EXPECT_EQ(sent(ds), std::vector<BrickId>{0});
}

TEST(Scheduler, NoWorkIsPlacedOnAnAgentLastKnownPausedOrSilentEvenWhenItsJobIsGone) {
  for (const bool silent : {false, true}) {
    Driver d({{2, 1, 1}}, Viewpoint{true, {0, 0, 0}, {0, 0, 1}}, "dynamic");  // two independent bricks
    d.on(0, Event::joined(0, 1));                                             // brick 0
    d.on(1, silent ? Event::silent(0) : Event::paused(0));
    // Its job fails (or comes back late): the agent has no job, but it is still paused.
    const auto ds = d.on(2, Event::ready(0));
    EXPECT_TRUE(sent(ds).empty()) << (silent ? "silent" : "paused");
    const auto other = d.on(2, Event::joined(1, 1));
    ASSERT_EQ(sent(other).size(), 1u);
    EXPECT_EQ(other[0].agent, 1) << "the brick goes to the agent that is not paused";
  }
}

TEST(Scheduler, ABatchThatThrowsLeavesTheNextEventDispatching) {
  Driver d({{2, 1, 1}}, Viewpoint{true, {0, 0, 0}, {0, 0, 1}}, "combined");  // two independent bricks
  std::vector<Decision> out;
  // The second event is for an agent that never joined: refused, after agent 0 joined.
  EXPECT_THROW(d.sched.handle_all(0, {Event::joined(0, 1), Event::paused(7)}, out), std::invalid_argument);
  EXPECT_TRUE(out.empty()) << "no dispatch inside a batch";
  // The batch is over however it ended: the next event dispatches to both agents.
  EXPECT_EQ(sent(d.on(0, Event::joined(1, 1))).size(), 2u);
}

TEST(Scheduler, SkippedBrickClearsItsBackNeighboursFlagsAtOnce) {
  Driver d({{3, 1, 1}}, kCorner, "dynamic");
  d.on(0, Event::skipped(0));
  EXPECT_EQ(d.sched.flag(1), 0);
  const auto ds = d.on(0, Event::joined(0, 1));
  EXPECT_EQ(sent(ds), std::vector<BrickId>{1});
}

TEST(Scheduler, SkippingABrickInFlightCancelsItsCopy) {
  Driver d({{2, 1, 1}}, kCorner, "dynamic");
  d.on(0, Event::joined(0, 1));
  const auto ds = d.on(1, Event::skipped(0));
  EXPECT_TRUE(has(ds, K::kCancel, 0));
  EXPECT_EQ(sent(ds), std::vector<BrickId>{1}) << "agent 0 is free again and brick 1 is combinable";
}

TEST(Scheduler, LostAgentsJobIsSentAgain) {
  Driver d({{1, 1, 1}}, kCorner, "dynamic");
  d.on(0, Event::joined(0, 1));
  d.on(0, Event::joined(1, 1));
  const auto ds = d.on(5, Event::lost(0));
  ASSERT_EQ(ds.size(), 1u);
  EXPECT_EQ(ds[0], (Decision{K::kSend, 0, 1, CopyKind::kPrimary}));
  EXPECT_TRUE(d.on(6, Event::result(0, 0)).empty()) << "a late result from a lost agent is ignored";
}

TEST(Scheduler, FastestIdleAgentIsServedFirst) {
  SchedulerConfig c;
  c.min_send_interval_s = 1;  // holds the second brick back until all three agents are idle
  Driver d({{2, 1, 1}}, Viewpoint{true, {0, 0, 0}, {0, 0, 1}}, "dynamic", c);
  d.on(0, Event::joined(0, 4));
  d.on(0, Event::joined(1, 4));
  d.on(0, Event::joined(2, 1));
  const auto ds = d.tick(1);
  ASSERT_EQ(sent(ds).size(), 1u);
  EXPECT_EQ(ds[0].agent, 2);
}

TEST(Scheduler, SubmissionRateLimitSpacesSends) {
  SchedulerConfig c;
  c.min_send_interval_s = 1;
  Driver d({{4, 1, 1}}, Viewpoint{true, {0, 0, 0}, {0, 0, 1}}, "dynamic", c);  // no front neighbours on x
  std::vector<Decision> all;
  for (AgentId a = 0; a < 4; ++a)
    for (const auto& x : d.on(0, Event::joined(a, 1))) all.push_back(x);
  EXPECT_EQ(sent(all).size(), 1u);
  ASSERT_TRUE(d.sched.next_wakeup().has_value());
  EXPECT_DOUBLE_EQ(*d.sched.next_wakeup(), 1.0);
  EXPECT_TRUE(sent(d.tick(0.5)).empty());
  EXPECT_EQ(sent(d.tick(1.0)).size(), 1u);
}

TEST(Scheduler, CriticalPathPriorityPicksTheLongerChainFirst) {
  // 4x2 from the corner (-1, -1): after brick 0, bricks 1 (x-chain of 3 behind it) and 4 (y
  // row: 1 behind) are combinable; bottom levels differ, critical path sends 1 first.
  Driver d({{4, 2, 1}}, kCorner, "critical-path");
  d.on(0, Event::joined(0, 1));
  const auto ds = d.complete(1, d.on(1, Event::result(0, 0)));
  ASSERT_EQ(sent(ds).size(), 1u);
  EXPECT_EQ(sent(ds)[0], 1);
}

TEST(Scheduler, SpeedAwareLeavesASlowAgentIdleWhenAFastOneFinishesSooner) {
  Driver d({{2, 1, 1}}, Viewpoint{true, {0, 0, 0}, {0, 0, 1}}, "speed-aware");
  d.on(0, Event::joined(0, 1));                   // fast: takes brick 0, free at t = 1
  const auto ds = d.on(0, Event::joined(1, 10));  // slow: brick 1 would end at 10, on the fast one at 2
  EXPECT_TRUE(sent(ds).empty());
  const auto later = d.on(1, Event::result(0, 0));
  EXPECT_TRUE(has(later, K::kSend, 1));
  EXPECT_EQ(std::find_if(later.begin(), later.end(), [](auto& x) { return x.kind == K::kSend; })->agent, 0);
}

TEST(Scheduler, StragglerGetsOneBackupAndTheFirstResultCancelsTheOther) {
  // Nothing is pending here, so the end-game factor is set to the ordinary one (tested below).
  Driver d({{3, 1, 1}}, Viewpoint{true, {0, 0, 0}, {0, 0, 1}}, "backup:endgame_backup_factor=1.5");
  d.on(0, Event::joined(0, 1));
  d.on(0, Event::joined(1, 1));
  d.on(0, Event::joined(2, 1));  // bricks 0, 1, 2 out
  d.on(1, Event::result(0, 0));
  d.on(1, Event::result(1, 1));  // median 1 s; brick 2 on agent 2 is late
  EXPECT_TRUE(sent(d.tick(1.2), CopyKind::kBackup).empty());
  const auto ds = d.tick(1.6);
  ASSERT_EQ(sent(ds, CopyKind::kBackup), std::vector<BrickId>{2});
  EXPECT_TRUE(sent(d.tick(10), CopyKind::kBackup).empty()) << "at most one backup per brick";
  const AgentId backup_agent = std::find_if(ds.begin(), ds.end(), [](auto& x) { return x.kind == K::kSend; })->agent;
  const auto r = d.on(2, Event::result(2, backup_agent));
  EXPECT_TRUE(has(r, K::kCancel, 2));
  EXPECT_TRUE(has(r, K::kComposite, 2));
  EXPECT_EQ(d.sched.backup_count(), 1);
}

TEST(Scheduler, OnceNothingIsPendingAJobIsAStragglerAsSoonAsItIsLate) {
  // Brick 1 sits behind brick 0: while it is pending, brick 0 (1 s) is a straggler only at
  // 1.5 x its time; once nothing is pending, idle agents have nothing else to do, and a job is
  // a straggler at 1 x (endgame_backup_factor).
  Driver chain({{2, 1, 1}}, kCorner, "backup");
  chain.on(0, Event::joined(0, 1));
  chain.on(0, Event::joined(1, 1));
  EXPECT_TRUE(sent(chain.tick(1.2), CopyKind::kBackup).empty()) << "brick 1 is pending";
  EXPECT_EQ(sent(chain.tick(1.5), CopyKind::kBackup), std::vector<BrickId>{0});
  Driver one({{1, 1, 1}}, kCorner, "backup");
  one.on(0, Event::joined(0, 1));
  one.on(0, Event::joined(1, 1));
  EXPECT_TRUE(sent(one.tick(0.9), CopyKind::kBackup).empty());
  EXPECT_EQ(sent(one.tick(1.01), CopyKind::kBackup), std::vector<BrickId>{0}) << "end game: late at all";
  EXPECT_EQ(parse_policy("combined:endgame_backup_factor=2").endgame_backup_factor, 2);
}

TEST(Scheduler, ASlowAgentsJobKeyedBeforeAnyResultIsLookedAtAgainOnceTheMedianFalls) {
  // Sent before any result, a job's straggler time comes from its own agent's speed alone (10 s
  // on the slow one); the first result (1 s a cost) shows it late, and the idle fast agent,
  // which would finish it by 2 s, takes a backup at once rather than at 10 s.
  Driver d({{2, 1, 1}}, Viewpoint{true, {0, 0, 0}, {0, 0, 1}}, "backup:speed_aware=false");
  d.on(0, Event::joined(0, 1));
  d.on(0, Event::joined(1, 10));
  d.on(0, Event::joined(2, 10));  // idle: the end game starts before any result
  const auto r = d.on(1, Event::result(0, 0));
  EXPECT_EQ(sent(r, CopyKind::kBackup), std::vector<BrickId>{1});
  EXPECT_TRUE(has(r, K::kSend, 1) &&
              std::any_of(r.begin(), r.end(), [](const Decision& x) { return x.kind == K::kSend && x.agent == 0; }))
      << "onto the fast agent";
}

TEST(Scheduler, WhenPrimaryAndBackupAreBothLateAThirdCopyGoesAndNoMoreWhileBricksArePending) {
  // A blind manager cannot tell that both agents holding a brick were taken by their owners;
  // once the backup is as late as the primary was, the third copy (the rescue slot) goes. While
  // another brick is pending (brick 1, behind brick 0), that is all.
  Driver d({{2, 1, 1}}, kCorner, "backup:endgame_backup_factor=1.5");
  d.on(0, Event::joined(0, 1));
  d.on(0, Event::joined(1, 1));
  d.on(0, Event::joined(2, 1));
  d.on(0, Event::joined(3, 1));
  ASSERT_EQ(sent(d.tick(1.5), CopyKind::kBackup), std::vector<BrickId>{0});  // 1.5 x its 1 s
  ASSERT_TRUE(d.sched.next_wakeup().has_value());
  EXPECT_NEAR(*d.sched.next_wakeup(), 3, 1e-6) << "the backup is late 1.5 s after it was sent";
  EXPECT_TRUE(sent(d.tick(2.9), CopyKind::kRescue).empty());
  EXPECT_EQ(sent(d.tick(3), CopyKind::kRescue), std::vector<BrickId>{0});
  const auto later = d.tick(20);
  EXPECT_TRUE(sent(later, CopyKind::kRescue).empty() && sent(later, CopyKind::kBackup).empty())
      << "at most three copies while a brick is pending";
  const auto r = d.on(21, Event::result(0, 2));
  EXPECT_EQ(std::count_if(r.begin(), r.end(), [](auto& x) { return x.kind == K::kCancel; }), 2);
}

TEST(Scheduler, OnceNothingIsPendingALateBrickGetsUpToFiveCopies) {
  // The end game: idle agents have nothing else to do, and on a blind manager's pool whose
  // owners keep their agents long, three copies may all sit on taken agents (pool-2-167).
  Driver d({{1, 1, 1}}, kCorner, "backup:endgame_backup_factor=1.5");
  for (AgentId a = 0; a < 7; ++a) d.on(0, Event::joined(a, 1));
  EXPECT_EQ(sent(d.tick(1.5), CopyKind::kBackup), std::vector<BrickId>{0});
  EXPECT_EQ(sent(d.tick(3), CopyKind::kRescue), std::vector<BrickId>{0});
  EXPECT_EQ(sent(d.tick(4.5), CopyKind::kRescue), std::vector<BrickId>{0});
  EXPECT_EQ(sent(d.tick(6), CopyKind::kRescue), std::vector<BrickId>{0});
  EXPECT_TRUE(sent(d.tick(20), CopyKind::kRescue).empty()) << "at most five copies";
  EXPECT_EQ(Scheduler::max_copies(), 5);
  const auto r = d.on(21, Event::result(0, 4));
  EXPECT_EQ(std::count_if(r.begin(), r.end(), [](auto& x) { return x.kind == K::kCancel; }), 4);
}

TEST(Scheduler, PausedAgentsJobGetsARescueCopyAtOnce) {
  Driver d({{1, 1, 1}}, kCorner, "backup");
  d.on(0, Event::joined(0, 1));
  d.on(0, Event::joined(1, 1));
  const auto ds = d.on(0.5, Event::paused(0));
  EXPECT_EQ(sent(ds, CopyKind::kRescue), std::vector<BrickId>{0});
  Driver plain({{1, 1, 1}}, kCorner, "dynamic");
  plain.on(0, Event::joined(0, 1));
  plain.on(0, Event::joined(1, 1));
  EXPECT_TRUE(plain.on(0.5, Event::paused(0)).empty()) << "the paper's policies let the job wait";
}

TEST(Scheduler, RescueNeverTakesAnAgentAReadyBrickWouldGet) {
  // Three independent bricks, two agents: brick 2 waits. Agent 0 pauses; agent 2 joins and
  // gets brick 2 (a rescue duplicates work; the ready brick is new work). Agent 3, spare, rescues.
  Driver d({{3, 1, 1}}, Viewpoint{true, {0, 0, 0}, {0, 0, 1}}, "backup");
  d.on(0, Event::joined(0, 1));
  d.on(0, Event::joined(1, 1));
  d.on(0.2, Event::paused(0));
  const auto joined = d.on(0.3, Event::joined(2, 1));
  EXPECT_TRUE(sent(joined, CopyKind::kRescue).empty());
  EXPECT_EQ(sent(joined), std::vector<BrickId>{2});
  EXPECT_EQ(sent(d.on(0.4, Event::joined(3, 1)), CopyKind::kRescue), std::vector<BrickId>{0});
}

TEST(Scheduler, RescueGoesToTheAgentExpectedToFinishItFirst) {
  // Two independent bricks on two fast agents; a slow agent idles. When fast agent 0 pauses,
  // its job goes not to the idle slow agent (done at 10.5) but waits for fast agent 1 (free
  // at 1, done at 2). Backups off: the straggler rule would send a copy at 1 anyway.
  Driver d({{2, 1, 1}}, Viewpoint{true, {0, 0, 0}, {0, 0, 1}}, "backup:backups=false");
  d.on(0, Event::joined(0, 1));
  d.on(0, Event::joined(1, 1));
  d.on(0, Event::joined(2, 10));
  EXPECT_TRUE(sent(d.on(0.5, Event::paused(0)), CopyKind::kRescue).empty());
  // At 1 agent 1 is free; with no pause seen yet one is guessed to last a job, so agent 0 is
  // expected back at 0.5 + 1 + 0.5 = 2, no later than a rescue: the rescue goes at 1.5, when
  // the pause has lasted longer, to agent 1, not the idle slow one.
  EXPECT_TRUE(sent(d.on(1, Event::result(1, 1)), CopyKind::kRescue).empty());
  ASSERT_TRUE(d.sched.next_wakeup().has_value());
  const auto ds = d.tick(*d.sched.next_wakeup());
  ASSERT_EQ(sent(ds, CopyKind::kRescue), std::vector<BrickId>{0});
  EXPECT_EQ(std::find_if(ds.begin(), ds.end(), [](auto& x) { return x.kind == K::kSend; })->agent, 1);
}

TEST(Scheduler, WithNoPauseSeenYetAPauseIsGuessedToLastOneJob) {
  // Agent 0 (1 s a brick) pauses at 0.9 with 0.1 s of work left: back at 0.9 + 1 + 0.1 = 2,
  // sooner than a rescue on slow agent 1 (3.9), so none goes until the pause has lasted a job.
  Driver d({{1, 1, 1}}, kCorner, "backup:backups=false");
  d.on(0, Event::joined(0, 1));
  d.on(0, Event::joined(1, 3));
  EXPECT_TRUE(sent(d.on(0.9, Event::paused(0)), CopyKind::kRescue).empty());
  ASSERT_TRUE(d.sched.next_wakeup().has_value());
  EXPECT_NEAR(*d.sched.next_wakeup(), 1.9, 1e-3);
  EXPECT_EQ(sent(d.tick(*d.sched.next_wakeup()), CopyKind::kRescue), std::vector<BrickId>{0});
}

TEST(Scheduler, RescueWaitsWhileThePauseIsShorterThanUsualAndTheJobWouldBeBackFirst) {
  // Two independent 10-s bricks on agents 0 and 1; agent 2 idles. Pauses here last 1 s (agent
  // 2's, which ended). Agent 0 pauses at 2 with 8 s of work left: back at 2 + 1 + 8 = 11,
  // before a rescue on agent 2 (12), so none is sent; once the pause has lasted longer than
  // usual (t > 3) nobody knows when it ends, and the rescue goes.
  Driver d({{2, 1, 1}}, Viewpoint{true, {0, 0, 0}, {0, 0, 1}}, "backup");
  d.on(0, Event::joined(0, 10));
  d.on(0, Event::joined(1, 10));
  d.on(0, Event::joined(2, 10));
  d.on(0.1, Event::paused(2));
  d.on(1.1, Event::resumed(2));
  EXPECT_TRUE(sent(d.on(2, Event::paused(0)), CopyKind::kRescue).empty());
  ASSERT_TRUE(d.sched.next_wakeup().has_value());
  EXPECT_NEAR(*d.sched.next_wakeup(), 3, 1e-3) << "looked at again when the pause turns long";
  EXPECT_TRUE(sent(d.tick(2.9), CopyKind::kRescue).empty());
  const auto ds = d.tick(*d.sched.next_wakeup());
  ASSERT_EQ(sent(ds, CopyKind::kRescue), std::vector<BrickId>{0});
  EXPECT_EQ(std::find_if(ds.begin(), ds.end(), [](auto& x) { return x.kind == K::kSend; })->agent, 2);
}

TEST(Scheduler, MeasuredSpeedServesTheAgentThatReallyFinishesFirst) {
  // A chain 0 -> 1 -> 2. Agent 0 declares 1 s per cost but takes 5 s; agent 1 declares 2.
  // Measured (the declared figure weighs as one brick: (1 + 5) / 2 = 3 s), agent 1 is the
  // faster and gets brick 1; with declared speeds alone agent 0 keeps getting work.
  for (const bool measured : {true, false}) {
    Driver d({{3, 1, 1}}, kCorner, measured ? "dynamic:measured_speed=true" : "dynamic");
    d.on(0, Event::joined(0, 1));
    d.on(0, Event::joined(1, 2));
    const auto ds = d.complete(5, d.on(5, Event::result(0, 0)));
    const auto send = std::find_if(ds.begin(), ds.end(), [](auto& x) { return x.kind == K::kSend; });
    ASSERT_NE(send, ds.end());
    EXPECT_EQ(send->brick, 1);
    EXPECT_EQ(send->agent, measured ? 1 : 0) << (measured ? "measured" : "declared");
  }
  EXPECT_TRUE(parse_policy("combined").measured_speed);
  EXPECT_FALSE(parse_policy("dynamic").measured_speed) << "the paper's policies use the declared speeds";
}

TEST(Scheduler, PolicyNamesAndOptionsParse) {
  for (const auto& name : policy_names()) EXPECT_EQ(parse_policy(name).name, name);
  EXPECT_EQ(parse_policy("speculative:k=1").speculation_max_count, 1);
  EXPECT_THROW(parse_policy("fastest"), std::invalid_argument);
  EXPECT_THROW(parse_policy("speculative:k=9"), std::invalid_argument);
  EXPECT_THROW(parse_policy("speculative:k=x"), std::invalid_argument);
}

}  // namespace
}  // namespace bc::sched
