#pragma once
// A clairvoyant list schedule: an upper bound on the optimal makespan, for judging how loose
// the lower bounds are (docs/scheduling.md, random pools). It knows every owner's schedule in
// advance, which no manager does: bricks go in a priority order, each to the agent that would
// finish it first through its owner's availability; tiles are composited as soon as they are
// combinable, one at a time. Of the orders tried, the best whose held tiles (back before
// combinable) never exceed the budget. Results due at one instant are taken in visibility order
// (a schedule can stagger them by as little as it likes). Submission limits, losses and
// pause_on_jobs are not modelled: use it only on scenarios without them (the random pools).
#include "scheduler/simulator/scenario.h"

namespace bc::sched::sim {

struct ClairvoyantSchedule {
  double makespan = kNever;  // kNever: no order tried kept within the budget
  int peak_held_tiles = 0;
};

ClairvoyantSchedule clairvoyant_schedule(const Scenario& s);

}  // namespace bc::sched::sim
