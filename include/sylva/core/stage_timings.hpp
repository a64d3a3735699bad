// StageTimings — wall-clock milliseconds per named stage of one run of a method, in the order the
// stages were first declared or recorded, shared by every method, report and benchmark.
//
// Contract
// - A stage is identified by its name (non-empty; unique within one StageTimings). Its value is
//   std::nullopt while it has not run ("not run", e.g. an optional stage that was switched off,
//   declared with declare()), otherwise milliseconds >= 0. "Not run" and 0 ms are different.
// - record(name, ms) sets a stage (appending it when new, keeping its position otherwise);
//   add(name, ms) accumulates into it (a not-run or new stage starts at 0), for stages entered
//   several times (per tile, per scale). Negative or non-finite ms throw sylva::Error("timings", ...).
// - totalMs(): the explicitly set total (setTotalMs, e.g. the wall time of the whole call, which
//   includes work between stages) when set, otherwise the sum of the stages that ran.
// - append(other): other's stages after ours, in other's order; a name present in both is added
//   (not-run + not-run stays not-run). The explicit total is kept only if both had one (summed).
// - toJson(): exactly {"total_ms": T, "stages": [{"name": "...", "ms": m | null}, ...]}; fromJson
//   reads that shape back (throws sylva::Error(subject, ...) on anything else). toMsObject():
//   the flat shape of the older per-item fields, {"<stage>": ms (0 when not run), ..., "total": T}.
// - median(runs): per stage the median over the runs where it ran (not run in every run stays not
//   run), stages in first-seen order; the total is the median of the runs' totals.
// - ScopedStage records the elapsed time since its construction into a StageTimings (or nothing
//   when given nullptr) when it is destroyed or stop() is called, whichever comes first.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace sylva {

struct StageTiming {
  std::string name;
  std::optional<double> ms;  // nullopt = not run
};

class StageTimings {
 public:
  StageTimings() = default;

  // A stage that belongs to the method but has not run (yet): listed with "ms": null.
  void declare(std::string_view name);
  void record(std::string_view name, double ms);
  void add(std::string_view name, double ms);
  void setTotalMs(double ms);

  // nullopt when the stage is unknown or did not run.
  std::optional<double> ms(std::string_view name) const;
  bool contains(std::string_view name) const noexcept { return find(name) != nullptr; }
  bool ran(std::string_view name) const noexcept;
  double totalMs() const noexcept;
  const std::vector<StageTiming>& stages() const noexcept { return stages_; }
  bool empty() const noexcept { return stages_.empty(); }

  void append(const StageTimings& other);

  nlohmann::json toJson() const;
  nlohmann::json toMsObject() const;
  static StageTimings fromJson(const nlohmann::json& j, const std::string& subject);
  static StageTimings median(const std::vector<StageTimings>& runs);

 private:
  const StageTiming* find(std::string_view name) const noexcept;
  StageTiming& slot(std::string_view name);

  std::vector<StageTiming> stages_;
  std::optional<double> total_;
};

class ScopedStage {
 public:
  using Clock = std::chrono::steady_clock;
  ScopedStage(StageTimings* timings, std::string name)
      : timings_(timings), name_(std::move(name)), start_(Clock::now()) {}
  ScopedStage(const ScopedStage&) = delete;
  ScopedStage& operator=(const ScopedStage&) = delete;
  ~ScopedStage() { stop(); }

  // Records (adds) the elapsed milliseconds once; later calls do nothing. Returns them.
  double stop();

 private:
  StageTimings* timings_;
  std::string name_;
  Clock::time_point start_;
  bool stopped_ = false;
  double ms_ = 0.0;
};

// Milliseconds elapsed since `start` on the steady clock.
inline double millisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace sylva
