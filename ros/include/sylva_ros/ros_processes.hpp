// Starting and stopping a ROS 1 master and nodes as child processes — for the node's test and its
// benchmark, which need a real rosmaster on a port nobody else uses.
//
// freeTcpPort(): a loopback port the kernel had free a moment ago (bind to port 0).
// spawnProcess(argv, log): fork + execvp in its own process group, stdout and stderr to `log`;
// returns the pid (execvp failure: the child exits 127).
// stopProcess(pid): SIGINT, up to 5 s for a clean exit, then SIGKILL to the group; always reaps.
// Returns the exit status as a shell reports it (128 + signal for a killed process).
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace sylva::ros1 {

int freeTcpPort();
pid_t spawnProcess(const std::vector<std::string>& argv, const std::filesystem::path& log);
int stopProcess(pid_t pid);

}  // namespace sylva::ros1
