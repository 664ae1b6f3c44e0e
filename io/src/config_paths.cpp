#include <usbl/io/config_paths.hpp>

#include <string>

namespace usbl::io {

void rebase_relative_paths(SystemConfig& config, const std::filesystem::path& from_config,
                           const std::filesystem::path& to_config) {
  const auto new_dir = std::filesystem::absolute(to_config).parent_path();
  const auto rebase = [&](std::string& relative_to_config) {
    if (relative_to_config.empty() || std::filesystem::path(relative_to_config).is_absolute()) return;
    const auto file = std::filesystem::absolute(from_config.parent_path() / relative_to_config);
    relative_to_config = file.lexically_normal().lexically_relative(new_dir).string();
  };
  if (config.sound_velocity) rebase(config.sound_velocity->profile_csv);
  rebase(config.pings.times_csv);
  for (auto& t : config.transponders) rebase(t.track_csv);
}

}  // namespace usbl::io
