#pragma once
/// \file
/// \brief Output paths checked before any work, so a long run never ends in an unwritable file.

#include <filesystem>
#include <string>
#include <vector>

namespace usbl::core {

/// \brief A file to be written: its folder exists and is writable, and it is not a folder.
/// Throws UsageError when it names a folder, std::runtime_error when the folder is missing or
/// read-only; `option` ("--out") starts the message. An empty path is not checked.
void check_output_file(const std::string& option, const std::filesystem::path& path);

/// \brief A folder to be written into (created later if its parent exists): it is not a file.
void check_output_folder(const std::string& option, const std::filesystem::path& path);

/// \brief The values of the input options (`--config`, `--wav`, ...) among `arguments` (the
/// words after the sub-command), comma separated: what an out-of-memory message names.
[[nodiscard]] std::string input_arguments(const std::vector<std::string>& arguments);

}  // namespace usbl::core
