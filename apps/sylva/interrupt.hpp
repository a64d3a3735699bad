// SIGINT / SIGTERM during a run: finish (or roll back) the current item, write the report marked
// "interrupted": true, exit 130 with one line.
//
// installInterruptHandlers() (main) makes the first SIGINT or SIGTERM only set a flag; a second
// one restores the default action and re-raises it, so a user can always kill a run that does not
// stop. Commands ask at safe points — between items, before writing outputs:
//   if (interruptRequested()) ...          // batch loops: stop, write the report, then
//   throwIfInterrupted();                  // throws Interrupted, main prints the line, exit 130
// Every file is written atomically (io/atomic_write.hpp), so stopping between writes leaves no
// temporary; an item's products are all-or-nothing (product_writer.hpp). It also ignores SIGXFSZ,
// so a file-size limit or a full quota is a failed write (one error line, no partial file), not a
// killed process.
#pragma once

#include <stdexcept>
#include <string>

namespace sylva::cli {

inline constexpr int kExitInterrupted = 130;  // 128 + SIGINT, what shells report for Ctrl-C

void installInterruptHandlers();
bool interruptRequested() noexcept;

// Thrown at a safe point after an interrupt; `what()` is the line after "sylva: interrupted: "
// (e.g. "12 of 60 item(s) done; OUT/report.json lists them (rerun with --resume to finish)").
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(const std::string& what) : std::runtime_error(what) {}
};

// Throws Interrupted("<what>") when an interrupt was requested.
void throwIfInterrupted(const std::string& what = "nothing was written");

}  // namespace sylva::cli
