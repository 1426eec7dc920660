#pragma once
// A coupling scheme: in which order the growth and mechanics services are asked to advance, and
// what each request carries from the other service's replies. The scheme owns only that order and
// the data it hands across (sprouts, φ, ρ one way, kinematics the other). The session owns the
// services (process, transport, trace, failures) and the outputs, so another scheme (sub-cycled
// growth, iterated solves) is a new class here and no change to the session.
//
// The call order every scheme keeps towards its StepListener, so the session and its observers do
// not depend on which scheme runs:
//
//   for each step, in order: step 0 (kInitial), 1 .. N (kCoupled), N+1 (kFinal)
//     listener.step_started(step)
//     listener.needs_network(step)        once, before the step's GrowthStep is built
//     services.grow(...) / services.solve(...), in the scheme's own order and number
//     listener.step_completed(result)     the step's growth reply and all its solve replies
//
// kInitial is the seeded state with the initial no-load solve; kFinal is an apply-only GrowthStep
// that moves the final network with the final kinematics and has no solve. A scheme lets whatever
// the services throw (RunFailure, Interrupted) pass: the run stops there and the session records
// why.
#include <cstdint>
#include <memory>
#include <vector>

#include "protocol/envelope.hpp"

namespace angio::orchestrator {

namespace v1 = ::angiocosim::v1;

enum class StepKind { kInitial, kCoupled, kFinal };

struct Step {
  StepKind kind = StepKind::kCoupled;
  std::uint32_t index = 0;  // the header's step: 0, 1 .. N, N+1
  double time_begin = 0;    // days; the growth interval [time_begin, time_end]
  double time_end = 0;      // equal to time_begin for an apply-only step
};

// One finished step as observers see it. The references live until step_completed returns.
struct StepResult {
  const Step& step;
  const v1::GrowthReply& growth;
  const std::vector<v1::MechanicsReply>& solves;  // in solve order; empty for kFinal
};

// The services as a scheme calls them. Replies come back checked against the mesh (φ per element,
// kinematics per node, a converged solver report); every failure is thrown, never returned.
class CoupledServices {
 public:
  virtual ~CoupledServices() = default;
  virtual v1::GrowthReply grow(std::uint32_t step, v1::GrowthStep request) = 0;
  virtual v1::MechanicsReply solve(std::uint32_t step, std::uint32_t iteration,
                                   v1::MechanicsSolve request) = 0;
};

// Where a scheme reports its progress (the session: it times the steps and tells the observers).
class StepListener {
 public:
  virtual ~StepListener() = default;
  virtual void step_started(const Step& step) = 0;
  // Whether the step's GrowthStep must ask for the network and the fields (a frame is due).
  virtual bool needs_network(const Step& step) = 0;
  virtual void step_completed(const StepResult& result) = 0;
};

class CouplingScheme {
 public:
  virtual ~CouplingScheme() = default;
  // Runs every step, 0 through the final one, in the call order above.
  void run(CoupledServices& services, StepListener& listener) { run_from(services, listener, 0); }
  // The same from `first_step` on: a resumed run starts at k + 1 after replay() of steps 0 .. k.
  virtual void run_from(CoupledServices& services, StepListener& listener,
                        std::uint32_t first_step) = 0;
  // A step completed before the resume (from the trace): take from its replies what the scheme
  // carries into the next step, as if it had run it.
  virtual void replay(const StepResult& result) = 0;
};

}  // namespace angio::orchestrator
