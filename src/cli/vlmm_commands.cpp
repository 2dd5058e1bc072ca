#include "cli/commands.hpp"
namespace talkhead::cli {
void add_vlmm_commands(CLI::App&, Actions&) {}
}
