// brake-hil-soak: hours of a train under a random but seeded driver, offline (tools/soak/soak.h).
// Exit status: 0 every check passed, 1 a check failed, 2 bad arguments or configuration.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "config/loader/config_dir.h"
#include "config/loader/config_error.h"
#include "tools/soak/soak.h"

int main(int argc, char** argv) {
  CLI::App app{
      "brake-hil-soak: a long offline run under a random but seeded handle and power sequence, "
      "checking finiteness, the air-mass budget and memory"};
  brake_hil::soak::SoakOptions o;
  o.train_file = brake_hil::config::DefaultConfigPath("trains/freight-100.yaml");
  double minutes = -1.0;
  app.add_option("--train", o.train_file, "Train file")->capture_default_str();
  auto* hours = app.add_option("--hours", o.hours, "Simulated hours")->capture_default_str();
  app.add_option("--minutes", minutes, "Simulated minutes (instead of --hours)")->excludes(hours);
  app.add_option("--seed", o.seed, "Seed of the handle and power sequence")->capture_default_str();
  app.add_flag("--with-train,!--no-train", o.with_train,
               "Step the locomotive brake and the train dynamics too (default) or the air brake "
               "only");
  app.add_option("--report-every", o.report_every_s, "Status line period, simulated s")
      ->capture_default_str();
  app.add_option("--check-every", o.check_every_s, "Check period, simulated s")
      ->capture_default_str();
  app.add_option("--rss-baseline-after", o.rss_baseline_after_s,
                 "Memory baseline: the RSS at the first check at or after this time, s")
      ->capture_default_str();
  app.add_option("--rss-limit-kib", o.rss_limit_kib, "Allowed RSS growth after the baseline")
      ->capture_default_str();
  app.add_option("--inject-unbooked-leak", o.inject_unbooked_leak_kg_s,
                 "Test of the soak: take this many kg/s of air out of car 1's auxiliary "
                 "reservoir behind the mass budget's back");
  app.add_option("--inject-nan-at", o.inject_nan_at_s,
                 "Test of the soak: write a NaN into the pipe state at this time, s");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (minutes >= 0.0) o.hours = minutes / 60.0;
  if (!(o.hours > 0.0) || !(o.check_every_s > 0.0) || !(o.report_every_s > 0.0)) {
    std::fprintf(stderr,
                 "brake-hil-soak: error: --hours/--minutes, --check-every and --report-every "
                 "must be > 0\n");
    return 2;
  }
  try {
    return brake_hil::soak::RunSoak(o, stdout);
  } catch (const brake_hil::config::ConfigError& e) {
    std::fprintf(stderr, "brake-hil-soak: error: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "brake-hil-soak: error: %s\n", e.what());
    return 2;
  }
}
