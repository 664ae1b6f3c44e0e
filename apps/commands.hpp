#pragma once
/// \file
/// \brief Sub-command registration for the `usbl` program. Each sub-command lives in its own
/// cmd_*.cpp, adds its options to the CLI11 app and sets `action` when it is selected.

#include <CLI/CLI.hpp>

#include <functional>

namespace usbl::app {

/// \brief What main() runs after parsing: returns the exit status.
using Action = std::function<int()>;

void register_influence(CLI::App& app, Action& action);
void register_process(CLI::App& app, Action& action);
void register_calibrate(CLI::App& app, Action& action);
void register_simulate(CLI::App& app, Action& action);
void register_validate(CLI::App& app, Action& action);

}  // namespace usbl::app
