#include "interrupt.hpp"

#include <signal.h>

#include <atomic>

namespace sylva::cli {
namespace {

std::atomic<int> gSignal{0};

extern "C" void onSignal(int sig) {
  if (gSignal.exchange(sig) != 0) {
    // Second signal: the user insists. Default action (terminate) right away.
    ::signal(sig, SIG_DFL);
    ::raise(sig);
  }
}

}  // namespace

void installInterruptHandlers() {
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  // A file-size limit (RLIMIT_FSIZE) or a quota kills a process with SIGXFSZ by default, mid-write;
  // ignored, the write fails with EFBIG instead and the atomic writers report it and clean up.
  ::signal(SIGXFSZ, SIG_IGN);
}

bool interruptRequested() noexcept { return gSignal.load() != 0; }

void throwIfInterrupted(const std::string& what) {
  if (interruptRequested()) throw Interrupted(what);
}

}  // namespace sylva::cli
