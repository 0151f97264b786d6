// stairlab: offline experiments on the HRP-4 stair-climbing stabilizer of Caron et al. (ICRA 2019).
// The subcommands register themselves (runner/cli/Command.h); here: the app, the registration list
// in help order, parsing, dispatch, and the exit-code mapping.
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "runner/cli/Command.h"
#include "runner/common/ExitCode.h"
#include "runner/common/OutputFile.h"
#include "runner/common/StandardStreams.h"
#include "runner/common/StorageError.h"
#include "runner/store/ResultsDatabase.h"

namespace stairlab {
namespace {

// One line for a command line CLI11 refused: an unknown subcommand or option by name, otherwise
// CLI11's text prefixed with the subcommand.
std::string parseErrorMessage(const CLI::App& app, int argc, char** argv, const CLI::ParseError& e) {
  std::set<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) names.insert(sub->get_name());
  int first = 1;
  while (first < argc && argv[first][0] == '-') ++first;  // options of the main command
  if (first >= argc) {
    if (argc > 1 && std::string(argv[1]) != "--help")
      return std::string("unknown option '") + argv[1] + "' (see stairlab --help)";
    return "a subcommand is required (see stairlab --help)";
  }
  if (first > 1) return std::string("unknown option '") + argv[1] + "' (see stairlab --help)";
  const std::string subcommand = argv[first];
  if (!names.contains(subcommand)) return "unknown subcommand '" + subcommand + "' (see stairlab --help)";
  if (dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr) {
    for (int i = first + 1; i < argc; ++i)
      if (argv[i][0] == '-' && argv[i][1] != '\0') {
        const std::string word = argv[i];
        const std::string option = word.substr(0, word.find('='));
        if (app.get_subcommand(subcommand)->get_option_no_throw(option) == nullptr)
          return subcommand + ": unknown option '" + option + "' (see stairlab " + subcommand + " --help)";
      }
  }
  return subcommand + ": " + e.what();
}

// "stairlab 0.1.0 (commit 0123456789ab, modified)": the project version and its checkout's commit.
std::string versionText() {
  const Provenance p = currentProvenance();
  std::string text = std::string("stairlab ") + p.stairlab_version + " (commit " +
                     (p.git_commit == "unknown" ? std::string("unknown") : p.git_commit.substr(0, 12));
  if (p.git_dirty == 1) text += ", modified";
  return text + ")";
}

// A lost printout makes a success (0, or 1: some runs failed) a storage failure (3).
int withStdoutChecked(int code) {
  const std::string error = stdoutWriteError();
  if (error.empty() || (code != kExitDone && code != kExitSomeRunsFailed)) return code;
  std::fprintf(stderr, "stairlab: %s\n", cannotWrite("-", "", error).c_str());
  return kExitStorageFailed;
}

int runCommandLine(int argc, char** argv) {
  CLI::App app{"stairlab: Bullet experiments on the HRP-4 stair-climbing stabilizer of Caron et al. (ICRA 2019)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", [] { return versionText(); }, "print the version and the commit, then exit");
  const std::vector<Command> commands = {
      registerModelCommand(app),  registerStandCommand(app),   registerRunCommand(app),     registerBenchCommand(app),
      registerPlotCommand(app),   registerOutputsCommand(app), registerSweepCommand(app),   registerQueryCommand(app),
      registerExportCommand(app), registerRunsCommand(app),    registerReportCommand(app),  registerKeysCommand(app),
      registerMergeCommand(app),  registerSlurmCommand(app),   registerReplayCommand(app),  registerFilmstripCommand(app),
      registerTuneCommand(app),   registerRerunCommand(app),   registerCompareCommand(app),
      registerPushLimitCommand(app),
  };

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "stairlab: %s\n", parseErrorMessage(app, argc, argv, e).c_str());
    return kExitBadInput;
  }
  try {
    for (const Command& command : commands)
      if (command.app->parsed()) return command.run();
  } catch (const StorageError& e) {
    std::fprintf(stderr, "stairlab: %s\n", e.what());
    return kExitStorageFailed;
  } catch (const std::bad_alloc&) {
    return exitOutOfMemory();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stairlab: %s\n", e.what());
    return kExitBadInput;
  }
  return kExitBadInput;
}

}  // namespace
}  // namespace stairlab

int main(int argc, char** argv) {
  stairlab::reserveStandardStreams();
  return stairlab::withStdoutChecked(stairlab::runCommandLine(argc, argv));
}
