#pragma once
// `reconstruct --distributed`: the camera nodes as local processes of this same binary, each
// listening on a loopback port the system picks, told back on a pipe; and the faults the
// transport tests inject into them (a node killed, restarted, stalled).
#include <sys/types.h>

#include <string>
#include <vector>

namespace hg {

class NodeProcesses {
 public:
  // One `hullgraph camera-node` per entry of `args` (the arguments after the subcommand, without
  // --listen); waits until each has bound its port. Throws InputError naming the node that
  // failed to start (its stderr is this process's).
  explicit NodeProcesses(std::vector<std::vector<std::string>> args, int startTimeoutMs = 120000);
  ~NodeProcesses();  // SIGTERM to every node still running, then reaped
  NodeProcesses(const NodeProcesses&) = delete;
  NodeProcesses& operator=(const NodeProcesses&) = delete;

  const std::vector<std::string>& endpoints() const { return endpoints_; }
  void kill(size_t node);      // SIGKILL, reaped
  void stall(size_t node);     // SIGSTOP: alive, connected, silent
  void resume(size_t node);    // SIGCONT
  // A killed node started again on the same endpoint.
  void restart(size_t node, int startTimeoutMs = 120000);

 private:
  void start(size_t node, const std::string& listen, int startTimeoutMs);
  std::vector<std::vector<std::string>> args_;
  std::vector<pid_t> pids_;
  std::vector<std::string> endpoints_;
};

// A fault to inject at a frame: "kill:C@F", "restart:C@F", "stall:C@F", "resume:C@F".
struct NodeFault {
  enum class Kind { Kill, Restart, Stall, Resume } kind;
  size_t camera = 0;
  uint32_t frame = 0;
};
// Throws InputError for a malformed fault.
NodeFault parseNodeFault(const std::string& text);

}  // namespace hg
