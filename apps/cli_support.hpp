#pragma once
/// \file
/// \brief What the sub-commands share: --quiet/--verbose/--progress/--lenient, output checks
/// made before any work, the figures they draw, and "exit 2, the command line is wrong".
#include <CLI/CLI.hpp>
#include <usbl/core/errors.hpp>
#include <usbl/core/output_checks.hpp>
#include <usbl/core/unknown_keys.hpp>
#include <usbl/io/gnuplot_figure.hpp>

#include <unistd.h>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

namespace usbl::app {

using core::check_output_file;
using core::check_output_folder;
using core::UsageError;

/// \brief How much the program says on stderr, and how it reads configurations.
struct Console {
  bool quiet = false, verbose = false, progress = false, lenient = false;
  [[nodiscard]] bool show_progress() const { return !quiet && (progress || ::isatty(::fileno(stderr)) != 0); }
  [[nodiscard]] core::UnknownKeyPolicy key_policy() const {
    return lenient ? core::UnknownKeyPolicy::warn : core::UnknownKeyPolicy::error;
  }
};

inline Console& console() {
  static Console instance;
  return instance;
}

inline void add_console_flags(CLI::App* sub, bool progress, bool lenient) {
  sub->add_flag("-q,--quiet", console().quiet, "print errors only (wins over --verbose)");
  sub->add_flag("-v,--verbose", console().verbose, "also print what was read and written");
  if (progress) sub->add_flag("--progress", console().progress, "show progress even when stderr is not a terminal");
  if (lenient) {
    sub->add_flag("--lenient", console().lenient,
                  "unknown configuration keys are warnings (default: errors with the closest known key)");
  }
}

/// \brief `usbl NAME: warning: ...` for each, unless --quiet.
inline void print_warnings(const std::string& name, const std::vector<std::string>& warnings) {
  if (console().quiet) return;
  for (const auto& warning : warnings) std::cerr << "usbl " << name << ": warning: " << warning << "\n";
}

/// \brief Draws each figure (`.file`, `.spec`) into `dir`; one line per missing plot, one per
/// written plot when `list_written`. Returns 1 when a plot is missing.
template <class Figures>
int render_figures(const std::string& name, const std::filesystem::path& dir, const Figures& figures,
                   bool list_written) {
  std::filesystem::create_directories(dir);
  int failures = 0;
  for (const auto& figure : figures) {
    const auto png = dir / figure.file;
    if (const auto error = io::render_png(figure.spec, png)) {
      std::cerr << "usbl " << name << ": plot " << png.string() << " missing: " << *error << "\n";
      ++failures;
    } else if (list_written) {
      std::cerr << "usbl " << name << ": wrote " << png.string() << "\n";
    }
  }
  return failures == 0 ? 0 : 1;
}

}  // namespace usbl::app
