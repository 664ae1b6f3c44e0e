// Placeholder until the `usbl validate` sub-command lands: registers nothing, so the
// program rejects the sub-command with a one-line error instead of pretending to run it.
#include "commands.hpp"

namespace usbl::app {
void register_validate(CLI::App& /*app*/, Action& /*action*/) {}
}  // namespace usbl::app
