// The subcommands of `stairlab`: each registers itself on the top-level CLI11 app from its own
// file (its options, their help text and defaults) and hands back what runs it once parsed.
// runner/cli/main.cpp lists the registrations in help order, parses, runs the one parsed and maps
// exceptions to exit codes; nothing else lives there.
#pragma once

#include <functional>
#include <string>

#include <CLI/CLI.hpp>

namespace stairlab {

struct Command {
  CLI::App* app = nullptr;   // the subcommand, parsed() after app.parse when it was named
  std::function<int()> run;  // runs it; returns the exit code, throws for bad input or storage
};

// An output file given on the command line: refused before anything runs when it is a folder
// (CommandLineError "command line: option '--out': 'DIR' is a directory, expected a file path").
void requireFilePath(const char* option, const std::string& path);

// One registration per subcommand, in `stairlab --help` order (the runner/cli/ file named after it,
// or for commands implemented in another room, the runner/cli/ file of that room's commands).
Command registerModelCommand(CLI::App& app);      // ModelCommand.cpp
Command registerStandCommand(CLI::App& app);      // StandCommand.cpp
Command registerRunCommand(CLI::App& app);        // RunCommand.cpp
Command registerBenchCommand(CLI::App& app);      // BenchCommand.cpp
Command registerPlotCommand(CLI::App& app);       // FigureCommands.cpp (runner/plot)
Command registerOutputsCommand(CLI::App& app);    // OutputsCommand.cpp
Command registerSweepCommand(CLI::App& app);      // SweepCommands.cpp (runner/sweep)
Command registerQueryCommand(CLI::App& app);      // StoreCommands.cpp (runner/store)
Command registerExportCommand(CLI::App& app);     // StoreCommands.cpp
Command registerRunsCommand(CLI::App& app);       // StoreCommands.cpp
Command registerReportCommand(CLI::App& app);     // FigureCommands.cpp (runner/report)
Command registerKeysCommand(CLI::App& app);       // KeysCommand.cpp
Command registerMergeCommand(CLI::App& app);      // StoreCommands.cpp
Command registerSlurmCommand(CLI::App& app);      // SweepCommands.cpp (runner/cluster)
Command registerReplayCommand(CLI::App& app);     // FigureCommands.cpp (runner/replay)
Command registerFilmstripCommand(CLI::App& app);  // FigureCommands.cpp (runner/replay)
Command registerTuneCommand(CLI::App& app);       // SweepCommands.cpp (runner/tune)
Command registerPushLimitCommand(CLI::App& app);  // SweepCommands.cpp (runner/tune)
Command registerRerunCommand(CLI::App& app);      // RerunCommand.cpp
Command registerCompareCommand(CLI::App& app);    // StoreCommands.cpp

}  // namespace stairlab
