#pragma once
// Makespan lower bounds for a scenario (docs/scheduling.md).
//   every policy:  the largest of
//     capacity        - the time by which the agents' available capacity covers the total work
//     indivisible     - for every k, the k largest agent capacities cover the k costliest bricks
//                       (a brick runs on one agent at a time), and the agents' whole bricks
//                       (each finishes at most the cheapest bricks its capacity covers) add up to n
//     submission      - n submissions at the manager's rate, then the cheapest job
//     costliest brick - the costliest brick on whichever agent finishes it first
//     compositing     - n tiles through the one compositor
//   critical path:    the costliest chain of front neighbours, each brick on whichever agent
//                     finishes it first through its owner's schedule; binds only policies that
//                     hold no tiles (EH and speculation render ahead of the order and can beat it).
// Pauses triggered by job numbers (pause_on_jobs) depend on the schedule and are left out.
#include "scheduler/simulator/scenario.h"

namespace bc::sched::sim {

struct LowerBounds {
  double capacity = 0;
  double indivisible = 0;
  double submission = 0;
  double costliest_brick = 0;
  double compositing = 0;
  double all_policies = 0;   // max of the five above
  double critical_path = 0;  // for policies that hold no tiles
};

LowerBounds lower_bounds(const Scenario& s);

}  // namespace bc::sched::sim
