#pragma once
/// \file
/// \brief Sub-command registration for the `usbl` program. Each sub-command lives in its own
/// cmd_*.cpp, adds its options to the CLI11 app and sets `action` when it is selected.

#include <CLI/CLI.hpp>

#include <cmath>
#include <functional>
#include <string>

namespace usbl::app {

/// \brief What main() runs after parsing: returns the exit status.
using Action = std::function<int()>;

void register_influence(CLI::App& app, Action& action);
void register_process(CLI::App& app, Action& action);
void register_calibrate(CLI::App& app, Action& action);
void register_simulate(CLI::App& app, Action& action);
void register_validate(CLI::App& app, Action& action);
void register_soundspeed(CLI::App& app, Action& action);
void register_geometry(CLI::App& app, Action& action);
void register_export(CLI::App& app, Action& action);
void register_import(CLI::App& app, Action& action);
void register_plan(CLI::App& app, Action& action);

/// \brief Accepts a finite number > 0 (or >= 0 when `allow_zero`); the message shows the bad text.
inline CLI::Validator number_at_least_zero(bool allow_zero) {
  return CLI::Validator(
      [allow_zero](std::string& text) -> std::string {
        std::size_t used = 0;
        double value = 0.0;
        try {
          value = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        const bool ok = used == text.size() && std::isfinite(value) && (allow_zero ? value >= 0.0 : value > 0.0);
        return ok ? std::string() : "'" + text + "' is not a " + (allow_zero ? "non-negative" : "positive") + " number";
      },
      allow_zero ? "NUMBER>=0" : "NUMBER>0");
}

}  // namespace usbl::app
