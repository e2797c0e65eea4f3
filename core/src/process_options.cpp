#include "heed/core/process_options.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <vector>

#include "heed/core/command_line.hpp"

namespace heed {

ParsedProcessOptions parse_process_options(int argc, char** argv, const std::string& program,
                                           const std::string& description, const AddOptions& add) {
  ProcessOptions o;
  std::string config_file;
  std::vector<std::string> sets;
  CLI::App app(description, program);
  command_line::format(app);
  command_line::add_config_options(app, config_file, sets,
                                   "override one parameter (repeatable), e.g. --set clock.real_time_factor=2");
  auto* realtime = app.add_flag_callback(
      "--realtime", [&o] { o.lockstep = false; }, "real-time mode: react to the clock as it comes (default)");
  app.add_flag("--lockstep", o.lockstep, "deterministic mode: react to every step, acknowledge it")->excludes(realtime);
  app.add_option("--seed", o.seed, "seed of everything random in this process (default: from the parameter file)")
      ->type_name("N")
      ->check(CLI::Range(0L, 2147483647L));
  app.add_option("--dds-config", o.dds_config, "Cyclone DDS configuration (default: deploy/dds/loopback.xml)")
      ->type_name("FILE");
  app.add_option("--domain", o.domain, "DDS domain (default: transport.domain_id)")
      ->type_name("N")
      ->check(CLI::Range(0, 232));
  if (add) add(app);
  app.footer("Exit status: 0 stopped, 1 runtime failure, 2 bad arguments or configuration.");
  if (auto exit = command_line::parse(app, argc, argv)) return {std::nullopt, *exit};
  auto config = config::load_with_sets(config_file, sets);
  if (!config) {
    std::fprintf(stderr, "%s: %s\n", program.c_str(), config.message().c_str());
    return {std::nullopt, command_line::kUsageError};
  }
  o.config = std::move(config).value();
  return {std::move(o), 0};
}

transport::DdsOptions dds_options(const ProcessOptions& options, std::string node_name) {
  transport::DdsOptions dds;
  dds.node_name = std::move(node_name);
  dds.domain_id = options.domain.value_or(options.config.integer("transport.domain_id"));
  if (!options.dds_config.empty()) dds.config_file = options.dds_config;
  dds.lockstep = options.lockstep;
  dds.liveliness_lease_s = options.config.number("transport.liveliness_lease_s");
  return dds;
}

}  // namespace heed
