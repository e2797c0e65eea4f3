// InprocSystem: a whole heed system in one process, stepped deterministically.
//
// One Bus, one ClockSource (the twin) and any number of Nodes, each on its own
// InprocTransport. step() is the in-process image of the DDS lock-step protocol of
// node.hpp:
//   1. poll the clock owner's transport (it receives the nodes' step k-1 output);
//   2. clock.advance(totals): physics step k, the twin's state and Clock k;
//   3. poll every node's transport, in the order the nodes were added;
//   4. call every node's on_clock(Clock k), in that order.
// So each node sees the clock owner's step-k state and the other nodes' step-(k-1)
// output (a node's step-k output reaches the others at step k+1), exactly as over
// DDS in lock-step, whatever the order of the nodes.
//
//   heed::InprocSystem system;
//   TwinNode twin(system.make_transport("twin"), ...);
//   ControllerNode controller(system.make_transport("controller"), ...);
//   system.set_clock(twin, system.transport("twin"));
//   system.add_node(controller, system.transport("controller"));
//   system.run(100000);
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "heed/core/inproc_transport.hpp"
#include "heed/core/node.hpp"

namespace heed {

class InprocSystem {
 public:
  InprocSystem();
  ~InprocSystem();
  InprocSystem(const InprocSystem&) = delete;
  InprocSystem& operator=(const InprocSystem&) = delete;

  std::shared_ptr<transport::Bus> bus() const;
  // A transport on this system's bus, owned by the system (lives as long as it).
  transport::InprocTransport& make_transport(std::string name);
  // The transport make_transport() created under `name`; throws std::out_of_range.
  transport::InprocTransport& transport(std::string_view name);

  // The clock owner and the transport it publishes on.
  void set_clock(ClockSource& clock, transport::Transport& clock_transport);
  // A node and the transport it reads and writes; stepped in the order added.
  void add_node(Node& node, transport::Transport& node_transport);

  // One step (see above). Requires set_clock(). Returns the Clock of the step.
  msg::Clock step();
  // Steps until the clock owner says finished() or `max_steps` steps ran; returns
  // the number of steps run.
  std::int64_t run(std::int64_t max_steps);
  // Calls every node's on_shutdown(), once (not done by the destructor: the nodes may
  // be destroyed first).
  void shutdown();

  // Samples written so far on each topic by every transport of the system (what a
  // lock-step Clock announces).
  std::vector<std::int64_t> totals() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace heed
