#include "runner/cli/OutputsCommand.h"
#include "runner/cli/Command.h"

#include <cstdio>
#include <memory>

#include "runner/common/OutputFields.h"
#include "runner/common/TraceFormat.h"
#include "runner/config/ClosedLoopMetrics.h"
#include "runner/sim/Stand.h"
#include "runner/sim/TraceRow.h"
#include "stabilizer/WalkingController.h"

namespace stairlab {
namespace {

template <class R>
std::string section(const char* title, bool markdown) {
  if (markdown) return std::string("## ") + title + "\n\n" + fieldsMarkdown<R>();
  return std::string(title) + "\n" + fieldsInfoText<R>();
}

std::string outputs(bool markdown) {
  const char* gap = "\n";
  return section<ClosedLoopMetrics>("Metrics of a run (`stairlab run`, the results database)", markdown) + gap +
         section<TraceRow>("Trace columns (`stairlab run --trace`, one row per control cycle)", markdown) + gap +
         section<StandResult>("Stand results (`stairlab stand`)", markdown) + gap +
         section<ControllerDiagnostics>("Controller diagnostics (`WalkingController::diagnostics()`)", markdown);
}

}  // namespace

std::string outputsMarkdown() { return outputs(true); }

std::string outputsJson() {
  return "{\"metrics\": " + fieldsInfoJson<ClosedLoopMetrics>() + ",\n\"trace_format\": " +
         std::to_string(kTraceFormat) + ",\n\"trace\": " + fieldsInfoJson<TraceRow>() +
         ",\n\"stand\": " + fieldsInfoJson<StandResult>() + ",\n\"diagnostics\": " +
         fieldsInfoJson<ControllerDiagnostics>() + "}\n";
}

int runOutputsCommand(bool markdown, bool json) {
  std::fputs((json ? outputsJson() : outputs(markdown)).c_str(), stdout);
  return 0;
}

Command registerOutputsCommand(CLI::App& app) {
  CLI::App* outputs = app.add_subcommand("outputs", "List every output field (metrics, trace columns, stand, diagnostics) with unit and meaning");
  struct Options {
    bool markdown = false;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  CLI::Option* markdown_flag = outputs->add_flag("--markdown", o->markdown, "print docs/outputs.md's Markdown tables");
  outputs->add_flag("--json", o->json, "print the lists as JSON (key, unit, values, doc, wall_clock per field)")
      ->excludes(markdown_flag);
  return {outputs, [o] { return runOutputsCommand(o->markdown, o->json); }};
}

}  // namespace stairlab
