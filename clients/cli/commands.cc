#include "clients/cli/command.h"

namespace balance::clients {

#define BALANCE_ID_COMMAND(name, factory, summary) std::unique_ptr<Command> factory();
#include "clients/cli/commands.def"
#undef BALANCE_ID_COMMAND

const std::vector<CommandEntry>& AllCommands() {
  static const std::vector<CommandEntry> kCommands = {
#define BALANCE_ID_COMMAND(name, factory, summary) {name, summary, &factory},
#include "clients/cli/commands.def"
#undef BALANCE_ID_COMMAND
  };
  return kCommands;
}

}  // namespace balance::clients
