// `focrt status`: the live state of a running stack, from its observer rings (StackProbe): supervisor
// state, safe action, fault, heartbeat age and setpoint vetting; per motor mode, fault, staleness, position,
// velocity, torque and temperature; per RT process cycles, overruns and cycle time. Once (half a second of
// samples) or, with watch, every half second until stopped. Not RT.
#pragma once

#include <cstdio>
#include <functional>
#include <string>

#include "focrt/cli/option_parser.hpp"

namespace focrt::stack_tools {

struct StatusOptions {
  std::string deployment_path;  // the robot name and the joint names from here, or
  std::string robot;            // just the robot name
  bool watch = false;
};

// focrt status's options, into `o`.
void add_status_options(cli::OptionParser& parser, StatusOptions& o);

// Returns the exit status: 0 after a report, 1 without RouDi or a probe, 2 for a bad deployment or neither
// a deployment nor a robot.
int run_status(const StatusOptions& o, const std::function<bool()>& stop_requested, std::FILE* out = stdout,
               std::FILE* err = stderr);

}  // namespace focrt::stack_tools
