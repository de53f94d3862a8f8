#include "cli/commands.hpp"
namespace kinedex::cli {
Command add_index_command(CLI::App& app) { return {app.add_subcommand("index", "todo"), [] { return 1; }}; }
Command add_info_command(CLI::App& app) { return {app.add_subcommand("info", "todo"), [] { return 1; }}; }
Command add_query_command(CLI::App& app) { return {app.add_subcommand("query", "todo"), [] { return 1; }}; }
}
