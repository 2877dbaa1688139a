#include "config/loader/scenario.h"

#include <algorithm>
#include <array>
#include <iterator>
#include <string>
#include <utility>

#include "config/loader/quantity.h"

namespace brake_hil::config {
namespace {

using models::HandlePosition;

constexpr std::array<std::pair<HandlePosition, const char*>, 7> kHandleNames = {{
    {HandlePosition::kRelease, "release"},
    {HandlePosition::kMinimumReduction, "minimum_reduction"},
    {HandlePosition::kServiceZone, "service_zone"},
    {HandlePosition::kFullService, "full_service"},
    {HandlePosition::kSuppression, "suppression"},
    {HandlePosition::kHandleOff, "handle_off"},
    {HandlePosition::kEmergency, "emergency"},
}};

std::string HandleNameList() {
  std::string s;
  for (const auto& [p, n] : kHandleNames) {
    if (!s.empty()) s.append(", ");
    s.append(n);
  }
  return s;
}

}  // namespace

const char* HandleName(models::HandlePosition p) {
  for (const auto& [pos, name] : kHandleNames)
    if (pos == p) return name;
  return "unknown";
}

bool ParseHandleName(const std::string& name, models::HandlePosition* out) {
  for (const auto& [pos, n] : kHandleNames) {
    if (name == n) {
      if (out != nullptr) *out = pos;
      return true;
    }
  }
  return false;
}

Scenario LoadScenario(const std::string& path) {
  const YAML::Node doc = LoadYamlFile(path);
  const MapReader root(doc, path, "", {"name", "description", "duration", "events"});
  Scenario s;
  s.file = path;
  s.name = root.String("name");
  (void)root.OptionalString("description");  // checked to be a string; not kept
  s.duration_s = root.Quantity("duration", Dimension::kTime);
  if (!(s.duration_s > 0.0)) root.Fail("duration", "must be > 0");

  const YAML::Node events = root.Node("events");
  const std::string events_path = root.KeyPath("events");
  if (!events.IsSequence() && !events.IsNull())
    root.Fail("events", "must be a list of {t, handle[, service_fraction]}");
  if (events.IsSequence()) {
    for (std::size_t i = 0; i < events.size(); ++i) {
      const MapReader e(events[i], path, IndexPath(events_path, i),
                        {"t", "handle", "service_fraction"});
      ScenarioEvent ev;
      ev.t_s = e.Quantity("t", Dimension::kTime);
      if (!(ev.t_s >= 0.0)) e.Fail("t", "must be >= 0");
      if (ev.t_s > s.duration_s)
        e.Fail("t",
               "after the end of the scenario (duration " + FormatNumber(s.duration_s) + " s)");
      if (!s.events.empty() && !(ev.t_s > s.events.back().t_s))
        e.Fail("t", "events must be strictly increasing in time (previous event at " +
                        FormatNumber(s.events.back().t_s) + " s)");
      const std::string handle = e.String("handle");
      if (!ParseHandleName(handle, &ev.handle.position))
        e.Fail("handle", "unknown handle position '" + handle + "' (use " + HandleNameList() + ")");
      if (ev.handle.position == HandlePosition::kServiceZone) {
        ev.handle.service_fraction = e.Number("service_fraction");
        if (!(ev.handle.service_fraction >= 0.0 && ev.handle.service_fraction <= 1.0))
          e.Fail("service_fraction",
                 "must be in 0..1 (0 = minimum reduction, 1 = full "
                 "service)");
      } else if (e.Has("service_fraction")) {
        e.Fail("service_fraction", "only allowed with handle: service_zone");
      }
      s.events.push_back(ev);
    }
  }
  return s;
}

models::HandleCommand HandleAt(const Scenario& s, double t_s) {
  // Last event with event.t <= t.
  const auto it = std::upper_bound(s.events.begin(), s.events.end(), t_s,
                                   [](double t, const ScenarioEvent& e) { return t < e.t_s; });
  if (it == s.events.begin()) return models::HandleCommand{};
  return std::prev(it)->handle;
}

}  // namespace brake_hil::config
