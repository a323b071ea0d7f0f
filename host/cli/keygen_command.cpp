// `brickcast keygen NAME`: a CURVE key pair for a manager or an agent.
#include <cstdio>
#include <memory>

#include "host/cli/commands.h"
#include "host/protocol/curve_keys.h"

namespace bc::cli {

void register_keygen_command(CLI::App& app) {
  auto name = std::make_shared<std::string>();
  auto force = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand("keygen", "Write a CURVE key pair: NAME.key (secret, mode 0600) and NAME.pub");
  cmd->add_option("name", *name, "File name stem")->required();
  cmd->add_flag("--force", *force, "Replace existing NAME.key / NAME.pub");
  cmd->callback([name, force] {
    write_key_files(*name, generate_key_pair(), *force);
    std::printf("wrote %s.key and %s.pub\n", name->c_str(), name->c_str());
  });
}

}  // namespace bc::cli
