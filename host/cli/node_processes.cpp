#include "host/cli/node_processes.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>

#include "engine/error.h"

namespace hg {

namespace {
std::string selfPath() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw InputError("cannot find this program's path to start the camera nodes");
  return std::string(buf, size_t(n));
}
}  // namespace

NodeProcesses::NodeProcesses(std::vector<std::vector<std::string>> args, int startTimeoutMs) : args_(std::move(args)) {
  pids_.assign(args_.size(), -1);
  endpoints_.assign(args_.size(), "");
  for (size_t i = 0; i < args_.size(); ++i) start(i, "tcp://127.0.0.1:*", startTimeoutMs);
}

NodeProcesses::~NodeProcesses() {
  for (pid_t p : pids_)
    if (p > 0) {
      ::kill(p, SIGCONT);
      ::kill(p, SIGTERM);
    }
  for (pid_t p : pids_)
    if (p > 0) waitpid(p, nullptr, 0);
}

void NodeProcesses::start(size_t node, const std::string& listen, int startTimeoutMs) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) throw InputError("cannot make a pipe for a camera node");
  const std::string exe = selfPath();
  std::vector<std::string> argv = {exe, "camera-node", "--listen", listen, "--announce-fd", "3"};
  argv.insert(argv.end(), args_[node].begin(), args_[node].end());
  const pid_t pid = fork();
  if (pid < 0) throw InputError("cannot start a camera node process");
  if (pid == 0) {
    // The node goes when this process goes, however it goes.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    dup2(fds[1], 3);  // dup2 clears close-on-exec on the copy
    std::vector<char*> cargs;
    for (std::string& a : argv) cargs.push_back(a.data());
    cargs.push_back(nullptr);
    execv(exe.c_str(), cargs.data());
    _exit(127);
  }
  close(fds[1]);
  pids_[node] = pid;
  std::string line;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(startTimeoutMs);
  while (line.find('\n') == std::string::npos) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
    pollfd p{fds[0], POLLIN, 0};
    if (left <= 0 || poll(&p, 1, int(left)) <= 0) break;
    char buf[256];
    const ssize_t n = read(fds[0], buf, sizeof buf);
    if (n <= 0) break;
    line.append(buf, size_t(n));
  }
  close(fds[0]);
  if (line.find('\n') == std::string::npos) {
    ::kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
    pids_[node] = -1;
    throw InputError("camera node " + std::to_string(node) + " did not start (see its error above)");
  }
  endpoints_[node] = line.substr(0, line.find('\n'));
}

void NodeProcesses::kill(size_t node) {
  if (pids_.at(node) <= 0) return;
  ::kill(pids_[node], SIGKILL);
  waitpid(pids_[node], nullptr, 0);
  pids_[node] = -1;
}

void NodeProcesses::stall(size_t node) {
  if (pids_.at(node) > 0) ::kill(pids_[node], SIGSTOP);
}

void NodeProcesses::resume(size_t node) {
  if (pids_.at(node) > 0) ::kill(pids_[node], SIGCONT);
}

void NodeProcesses::restart(size_t node, int startTimeoutMs) {
  kill(node);
  start(node, endpoints_.at(node), startTimeoutMs);
}

NodeFault parseNodeFault(const std::string& text) {
  const size_t colon = text.find(':'), at = text.find('@');
  auto bad = [&] { return InputError("fault '" + text + "': expected kill|restart|stall|resume:CAMERA@FRAME"); };
  if (colon == std::string::npos || at == std::string::npos || at < colon) throw bad();
  const std::string kind = text.substr(0, colon);
  NodeFault f{};
  if (kind == "kill") f.kind = NodeFault::Kind::Kill;
  else if (kind == "restart") f.kind = NodeFault::Kind::Restart;
  else if (kind == "stall") f.kind = NodeFault::Kind::Stall;
  else if (kind == "resume") f.kind = NodeFault::Kind::Resume;
  else throw bad();
  try {
    size_t used = 0;
    const std::string cam = text.substr(colon + 1, at - colon - 1), frame = text.substr(at + 1);
    f.camera = std::stoul(cam, &used);
    if (used != cam.size()) throw bad();
    f.frame = uint32_t(std::stoul(frame, &used));
    if (used != frame.size()) throw bad();
  } catch (const std::logic_error&) {
    throw bad();
  }
  return f;
}

}  // namespace hg
