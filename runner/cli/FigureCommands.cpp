// The command lines of the commands that draw or write documents from runs: plot (runner/plot),
// report (runner/report), replay and filmstrip (runner/replay), one registration each.
#include <memory>
#include <string>
#include <vector>

#include "runner/cli/Command.h"
#include "runner/plot/PlotCommand.h"
#include "runner/replay/FilmstripCommand.h"
#include "runner/replay/ReplayCommand.h"
#include "runner/report/ReportCommand.h"

namespace stairlab {

Command registerPlotCommand(CLI::App& app) {
  CLI::App* plot = app.add_subcommand("plot", "Plot traces like the paper's Figs. 4-6 (PNG, matplotlib)");
  struct Options {
    std::vector<std::string> traces;
    std::string out = "results", labels;
  };
  auto o = std::make_shared<Options>();
  plot->add_option("traces", o->traces, "trace CSV files written by `stairlab run --trace`")->required();
  plot->add_option("--out", o->out, "output directory")->capture_default_str();
  plot->add_option("--labels", o->labels, "comma-separated labels of the traces (comparison figure)");
  return {plot, [o] { return runPlotCommand(o->traces, o->out, o->labels); }};
}

Command registerReportCommand(CLI::App& app) {
  CLI::App* report = app.add_subcommand("report", "Report what a results database says about the paper's tuning and claims (Markdown, HTML, plots)");
  auto o = std::make_shared<ReportOptions>();
  report->add_option("db", o->db_path, "results database")->required();
  report->add_option("--out", o->out_dir, "output directory")->required();
  report->add_option("--experiment", o->experiment,
                     "report only this experiment's runs (default: every run, as one study)");
  return {report, [o] { return runReportCommand(*o); }};
}

Command registerReplayCommand(CLI::App& app) {
  CLI::App* replay = app.add_subcommand("replay", "Write a self-contained HTML page playing a traced run back in 3-D");
  auto o = std::make_shared<ReplayOptions>();
  replay->add_option("trace", o->trace_path, "trace CSV of `stairlab run --trace`")->required();
  replay->add_option("--out", o->out_path, "HTML file to write")->required();
  replay->add_option("--run", o->run_json_path, "the run's JSON of `stairlab run --out` (default: beside the trace)");
  replay->add_option("--rate", o->rate_hz, "frames per second of trace time in the page")->capture_default_str();
  return {replay, [o] { return runReplayCommand(*o); }};
}

Command registerFilmstripCommand(CLI::App& app) {
  CLI::App* filmstrip = app.add_subcommand("filmstrip", "Side-view strip of a traced run (PNG and SVG): silhouettes over the stairs");
  auto o = std::make_shared<FilmstripOptions>();
  filmstrip->add_option("trace", o->trace_path, "trace CSV of `stairlab run --trace`")->required();
  filmstrip->add_option("--out", o->out_path, "PNG file to write")->required();
  filmstrip->add_option("--svg", o->svg_path, "SVG file to write (default: the PNG's name with .svg)");
  filmstrip->add_option("--run", o->run_json_path, "the run's JSON of `stairlab run --out` (default: beside the trace)");
  filmstrip->add_option("--frames", o->frames, "number of frames, evenly spaced (0: one per step, plus the fall)")->capture_default_str();
  return {filmstrip, [o] { return runFilmstripCommand(*o); }};
}

}  // namespace stairlab
