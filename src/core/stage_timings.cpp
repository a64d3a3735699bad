#include "sylva/core/stage_timings.hpp"

#include <algorithm>
#include <cmath>

#include "sylva/core/error.hpp"

namespace sylva {

namespace {

void checkMs(double ms, std::string_view name) {
  if (!std::isfinite(ms) || ms < 0.0)
    throw Error("timings", "stage '" + std::string(name) + "': milliseconds must be finite and >= 0, got " +
                               std::to_string(ms));
}

}  // namespace

const StageTiming* StageTimings::find(std::string_view name) const noexcept {
  for (const auto& s : stages_)
    if (s.name == name) return &s;
  return nullptr;
}

StageTiming& StageTimings::slot(std::string_view name) {
  if (name.empty()) throw Error("timings", "a stage needs a non-empty name");
  for (auto& s : stages_)
    if (s.name == name) return s;
  stages_.push_back({std::string(name), std::nullopt});
  return stages_.back();
}

void StageTimings::declare(std::string_view name) { slot(name); }

void StageTimings::record(std::string_view name, double ms) {
  checkMs(ms, name);
  slot(name).ms = ms;
}

void StageTimings::add(std::string_view name, double ms) {
  checkMs(ms, name);
  auto& s = slot(name);
  s.ms = s.ms.value_or(0.0) + ms;
}

void StageTimings::setTotalMs(double ms) {
  checkMs(ms, "total");
  total_ = ms;
}

std::optional<double> StageTimings::ms(std::string_view name) const {
  const auto* s = find(name);
  return s ? s->ms : std::nullopt;
}

bool StageTimings::ran(std::string_view name) const noexcept {
  const auto* s = find(name);
  return s && s->ms.has_value();
}

double StageTimings::totalMs() const noexcept {
  if (total_) return *total_;
  double t = 0.0;
  for (const auto& s : stages_) t += s.ms.value_or(0.0);
  return t;
}

void StageTimings::append(const StageTimings& other) {
  const bool bothTotals = total_.has_value() && other.total_.has_value();
  const double total = bothTotals ? *total_ + *other.total_ : 0.0;
  for (const auto& s : other.stages_) {
    if (s.ms)
      add(s.name, *s.ms);
    else
      declare(s.name);
  }
  if (bothTotals)
    total_ = total;
  else
    total_.reset();
}

nlohmann::json StageTimings::toJson() const {
  nlohmann::json stages = nlohmann::json::array();
  for (const auto& s : stages_)
    stages.push_back({{"name", s.name}, {"ms", s.ms ? nlohmann::json(*s.ms) : nlohmann::json(nullptr)}});
  return {{"total_ms", totalMs()}, {"stages", std::move(stages)}};
}

nlohmann::json StageTimings::toMsObject() const {
  nlohmann::json o = nlohmann::json::object();
  for (const auto& s : stages_) o[s.name] = s.ms.value_or(0.0);
  o["total"] = totalMs();
  return o;
}

namespace {
double medianOf(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
}  // namespace

StageTimings StageTimings::median(const std::vector<StageTimings>& runs) {
  StageTimings out;
  if (runs.empty()) return out;
  for (const StageTimings& r : runs)
    for (const StageTiming& s : r.stages_) out.slot(s.name);  // first-seen order, not run
  for (StageTiming& s : out.stages_) {
    std::vector<double> v;
    for (const StageTimings& r : runs)
      if (const auto ms = r.ms(s.name)) v.push_back(*ms);
    if (!v.empty()) s.ms = medianOf(std::move(v));
  }
  std::vector<double> totals;
  for (const StageTimings& r : runs) totals.push_back(r.totalMs());
  out.total_ = medianOf(std::move(totals));
  return out;
}

StageTimings StageTimings::fromJson(const nlohmann::json& j, const std::string& subject) {
  if (!j.is_object() || !j.contains("stages") || !j["stages"].is_array())
    throw Error(subject, "timings: expected {\"total_ms\": number, \"stages\": [...]}");
  StageTimings out;
  for (const auto& s : j["stages"]) {
    if (!s.is_object() || !s.contains("name") || !s["name"].is_string() || !s.contains("ms") ||
        !(s["ms"].is_null() || s["ms"].is_number()))
      throw Error(subject, "timings: every stage needs \"name\" (string) and \"ms\" (number or null)");
    const auto name = s["name"].get<std::string>();
    if (out.contains(name)) throw Error(subject, "timings: stage '" + name + "' is listed twice");
    try {
      if (s["ms"].is_null())
        out.declare(name);
      else
        out.record(name, s["ms"].get<double>());
    } catch (const Error& e) {
      throw Error(subject, e.problem());
    }
  }
  if (j.contains("total_ms")) {
    if (!j["total_ms"].is_number()) throw Error(subject, "timings: \"total_ms\" must be a number");
    const double total = j["total_ms"].get<double>();
    if (std::abs(total - out.totalMs()) > 1e-9 * std::max(1.0, std::abs(total))) out.setTotalMs(total);
  }
  return out;
}

double ScopedStage::stop() {
  if (stopped_) return ms_;
  stopped_ = true;
  ms_ = millisecondsSince(start_);
  if (timings_) timings_->add(name_, ms_);
  return ms_;
}

}  // namespace sylva
