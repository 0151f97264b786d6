// The output field lists (metrics, trace row, stand result, controller diagnostics) are the single
// description of what stairlab writes: each covers its whole struct, the trace CSV and the JSON are
// written from them, failed writes leave nothing behind, and the README's tables are generated.
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "runner/cli/OutputsCommand.h"
#include "runner/common/Json.h"
#include "runner/common/OutputFields.h"
#include "runner/common/OutputFile.h"
#include "runner/common/StorageError.h"
#include "runner/common/TraceFormat.h"
#include "runner/experiment/ExperimentConfig.h"
#include "runner/sim/ClosedLoop.h"
#include "runner/sim/Stand.h"
#include "runner/sim/TraceWriter.h"
#include "stabilizer/WalkingController.h"

namespace stairlab {
namespace {

namespace fs = std::filesystem;

fs::path scratchDir() {
  const auto* info = testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(testing::TempDir()) / ("stairlab_output_fields_" + std::to_string(::getpid())) / info->name();
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// "" when the field list names every member of R: laid end to end with the padding their
// alignments require, the fields fill R exactly (a member left out leaves a hole).
template <class R>
std::string layoutHole() {
  struct Span {
    size_t offset, size, align;
    std::string key;
  };
  R record{};
  std::vector<Span> spans;
  visitFields(record, [&](const char* key, const auto& value, const FieldInfo&) {
    const auto offset = static_cast<size_t>(reinterpret_cast<const char*>(&value) - reinterpret_cast<const char*>(&record));
    spans.push_back({offset, sizeof(value), alignof(std::decay_t<decltype(value)>), key});
  });
  std::sort(spans.begin(), spans.end(), [](const Span& a, const Span& b) { return a.offset < b.offset; });
  auto roundUp = [](size_t n, size_t align) { return (n + align - 1) / align * align; };
  size_t end = 0;
  for (const Span& s : spans) {
    if (s.offset != roundUp(end, s.align)) return "a member before '" + s.key + "' is not in the field list";
    end = s.offset + s.size;
  }
  if (roundUp(end, alignof(R)) != sizeof(R)) return "a member after '" + spans.back().key + "' is not in the field list";
  return "";
}

TEST(OutputFields, EachListCoversItsWholeStruct) {
  EXPECT_EQ(layoutHole<ClosedLoopMetrics>(), "");
  EXPECT_EQ(layoutHole<TraceRow>(), "");
  EXPECT_EQ(layoutHole<StandResult>(), "");
  EXPECT_EQ(layoutHole<ControllerDiagnostics>(), "");
}

template <class R>
std::vector<std::string> listKeys() {
  std::vector<std::string> keys;
  R record{};
  visitFields(record, [&](const char* key, const auto&, const FieldInfo&) { keys.emplace_back(key); });
  return keys;
}

// Keys of a flat JsonObject's text, in order.
std::vector<std::string> jsonKeys(const std::string& text) {
  std::vector<std::string> keys;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const size_t open = line.find('"'), close = line.find("\": ");
    if (open != std::string::npos && close != std::string::npos) keys.push_back(line.substr(open + 1, close - open - 1));
  }
  return keys;
}

TEST(OutputFields, JsonKeysAreTheFieldLists) {
  EXPECT_EQ(jsonKeys(ClosedLoopMetrics{}.toJson().str()), listKeys<ClosedLoopMetrics>());
  EXPECT_EQ(jsonKeys(StandResult{}.toJson().str()), listKeys<StandResult>());
  // The metric names the results database and the sweeps have always used, in this order.
  EXPECT_EQ(listKeys<ClosedLoopMetrics>(),
            (std::vector<std::string>{"fell", "fall_time_s", "fall_reason", "steps_planned", "steps_completed",
                                      "climb_time_s", "touchdown_force_peak_n", "feet_on_final_contacts",
                                      "landing_error_max_m", "landing_drift_max_m", "plan_duration_s", "push_time_s", "push_impulse_applied_ns", "dcm_error_rms_m", "dcm_error_max_m", "zmp_error_rms_m",
                                      "zmp_error_max_m", "zmp_offset_rms_m", "dcm_error_rms_walking_m",
                                      "zmp_error_rms_walking_m", "dcm_error_hf_rms_m", "dcm_error_peak_hz", "com_error_rms_m", "foot_slip_max_m", "base_tilt_max_rad", "max_knee_torque_nm", "max_knee_velocity_rad_s", "knee_velocity_limit_rad_s", "peak_mech_power_w",
                                      "min_shank_clearance_m", "min_shank_clearance_time_s", "min_shank_clearance_tread",
                                      "min_swing_shank_clearance_m", "qp_failures", "mpc_failures", "ik_failures", "ctrl_cycle_median_ms",
                                      "ctrl_cycle_p99_ms", "physics_step_median_ms", "realtime_factor", "wall_time_s",
                                      "controller_share"}));
}

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  for (std::string field; std::getline(in, field, ',');) fields.push_back(field);
  return fields;
}

// A 0.3 s run on flat ground: its trace header is the field list (tau_ and q_ once per model joint) and
// every row has one value per column, numbers with the unit's precision.
TEST(OutputFields, TraceOfARunIsWrittenFromTheFieldList) {
  const fs::path dir = scratchDir();
  ClosedLoopSetup setup = closedLoopSetup(loadExperiment(std::string(STAIRLAB_SOURCE_DIR) + "/experiments/flat-walk.yaml",
                                                         {"simulation.duration_s=0.3"}));
  setup.trace_path = (dir / "trace.csv").string();
  const ClosedLoopMetrics m = runClosedLoop(setup);
  ASSERT_EQ(m.fell, 0);
  std::ifstream in(setup.trace_path);
  std::string format, header;
  ASSERT_TRUE(std::getline(in, format));
  EXPECT_EQ(format, kTraceFormatLine);
  ASSERT_TRUE(std::getline(in, header));
  std::vector<std::string> expected;
  std::vector<std::string> joints;
  for (const auto& j : loadRobotModel(setup.urdf_path).joints) joints.push_back(j.name);
  for (const std::string& key : listKeys<TraceRow>()) {
    if (key == "tau_" || key == "q_")
      for (const auto& j : joints) expected.push_back(key + j);
    else
      expected.push_back(key);
  }
  EXPECT_EQ(splitCsv(header), expected);
  int rows = 0;
  for (std::string line; std::getline(in, line); ++rows) {
    const std::vector<std::string> values = splitCsv(line);
    ASSERT_EQ(values.size(), expected.size()) << "row " << rows;
    EXPECT_EQ(values[3].size() - values[3].find('.') - 1, 6u) << "dcm_ref_x_m in m has 6 decimals: " << values[3];
  }
  EXPECT_EQ(rows, 60);  // 0.3 s at 5 ms
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename(), "trace.csv") << "left behind: " << entry.path();
}

// Every scalar trace column with a unit names it (trace format 2): m, rad, N, s and N·m as the
// metrics spell them (_m, _rad, _n, _s, _nm); dimensionless and text columns carry none.
TEST(OutputFields, TraceColumnsCarryTheirUnit) {
  const std::vector<std::pair<std::string, std::string>> suffixes = {
      {"m", "_m"}, {"rad", "_rad"}, {"N", "_n"}, {"s", "_s"}, {"N·m", "_nm"}};
  TraceRow row;
  int checked = 0;
  visitFields(row, [&](const char* key, const auto& value, const FieldInfo& info) {
    if constexpr (!std::is_same_v<std::decay_t<decltype(value)>, Eigen::VectorXd>) {
      const std::string unit = info.unit, name = key;
      if (unit.empty() || unit == "1") return;
      const auto it = std::find_if(suffixes.begin(), suffixes.end(), [&](const auto& s) { return s.first == unit; });
      ASSERT_NE(it, suffixes.end()) << name << ": unit " << unit << " has no suffix here";
      EXPECT_TRUE(name.ends_with(it->second)) << name << " in " << unit << " lacks " << it->second;
      ++checked;
    }
  });
  EXPECT_EQ(checked, static_cast<int>(scalarTraceColumns().size()) - 3);  // phase, step, zmp_valid
}

// Format 2's renames are listed once per language: runner/common/TraceFormat.h and
// runner/plot/trace_format.py hold the same pairs and version, and each new name is a column.
TEST(OutputFields, TraceFormatRenamesAgreeBetweenLanguages) {
  std::ifstream in(std::string(STAIRLAB_SOURCE_DIR) + "/runner/plot/trace_format.py");
  const std::string python((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t open = python.find("RENAMED_IN_FORMAT_2 = {"), close = python.find('}', open);
  ASSERT_NE(open, std::string::npos);
  std::vector<std::pair<std::string, std::string>> pairs;
  std::vector<std::string> quoted;
  for (size_t at = python.find('"', open); at < close; at = python.find('"', at + 1)) {
    const size_t end = python.find('"', at + 1);
    quoted.push_back(python.substr(at + 1, end - at - 1));
    at = end;
  }
  ASSERT_EQ(quoted.size() % 2, 0u);
  for (size_t i = 0; i + 1 < quoted.size(); i += 2) pairs.emplace_back(quoted[i], quoted[i + 1]);
  std::vector<std::pair<std::string, std::string>> cpp;
  for (const auto& [old_name, new_name] : kTraceColumnsRenamedInFormat2) cpp.emplace_back(old_name, new_name);
  EXPECT_EQ(pairs, cpp);
  EXPECT_EQ(cpp.size(), 24u);
  EXPECT_NE(python.find("\nFORMAT = " + std::to_string(kTraceFormat) + "\n"), std::string::npos);
  EXPECT_NE(python.find("FORMAT_PREFIX = \"" + std::string(kTraceFormatPrefix) + "\""), std::string::npos);
  const std::vector<std::string> columns = scalarTraceColumns();
  for (const auto& [old_name, new_name] : cpp) {
    EXPECT_NE(std::find(columns.begin(), columns.end(), new_name), columns.end()) << new_name;
    EXPECT_EQ(std::find(columns.begin(), columns.end(), old_name), columns.end()) << old_name;
  }
}

// `stairlab outputs --json`: the four field lists as arrays of {key, unit, values, doc, wall_clock}
// in field-list order, and the trace format, parsed back by a JSON reader (yaml-cpp).
TEST(OutputFields, OutputsJsonIsTheFieldLists) {
  const YAML::Node json = YAML::Load(outputsJson());
  const auto keysOf = [&](const char* list) {
    std::vector<std::string> keys;
    for (const auto& field : json[list]) keys.push_back(field["key"].as<std::string>());
    return keys;
  };
  EXPECT_EQ(keysOf("metrics"), listKeys<ClosedLoopMetrics>());
  EXPECT_EQ(keysOf("stand"), listKeys<StandResult>());
  std::vector<std::string> trace = listKeys<TraceRow>();
  for (auto& key : trace)
    if (key == "tau_" || key == "q_") key += "<JOINT>";
  EXPECT_EQ(keysOf("trace"), trace);
  EXPECT_EQ(json["trace_format"].as<int>(), kTraceFormat);
  EXPECT_FALSE(keysOf("diagnostics").empty());
  for (const auto& field : json["metrics"]) {
    const std::string key = field["key"].as<std::string>();
    EXPECT_EQ(field["wall_clock"].as<bool>(), isTimingMetric(key)) << key;
    EXPECT_FALSE(field["doc"].as<std::string>().empty()) << key;
  }
  EXPECT_EQ(json["metrics"][0]["unit"].as<std::string>(), "1");
}

// Leftover temporary files beside `dir`'s targets ("*.tmp.*").
std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> found;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().filename().string().find(".tmp.") != std::string::npos) found.push_back(entry.path().string());
  return found;
}

// A trace whose target cannot take the file (a directory) throws StorageError at commit and
// removes its temporary file; a writer dropped without commit (a run that threw) removes it too.
TEST(OutputFields, FailedTraceLeavesNoTemporaryFile) {
  const fs::path dir = scratchDir();
  const fs::path target = dir / "taken";
  fs::create_directories(target / "inside");
  TraceRow row;
  row.tau_nm.setZero(2);
  row.q_rad.setZero(2);
  {
    TraceWriter writer(target.string(), {"A", "B"});
    writer.write(row);
    try {
      writer.commit();
      ADD_FAILURE() << "commit onto a directory succeeded";
    } catch (const StorageError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(target.string() + ": cannot write trace: ", 0), 0u) << e.what();
    }
  }
  EXPECT_EQ(temporaries(dir), std::vector<std::string>{});
  { TraceWriter dropped((dir / "dropped.csv").string(), {"A", "B"}); }
  EXPECT_EQ(temporaries(dir), std::vector<std::string>{});
  EXPECT_FALSE(fs::exists(dir / "dropped.csv"));
  try {
    TraceWriter nowhere((dir / "missing" / "trace.csv").string(), {"A"});
    ADD_FAILURE() << "a trace in a missing folder was opened";
  } catch (const StorageError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "missing" / "trace.csv").string() + ": cannot write trace: No such file or directory");
  }
}

TEST(OutputFields, FailedAtomicWriteLeavesNoTemporaryFile) {
  const fs::path dir = scratchDir();
  fs::create_directories(dir / "result.json");
  try {
    writeOutputFile((dir / "result.json").string(), "{}\n");
    ADD_FAILURE() << "wrote onto a directory";
  } catch (const StorageError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "result.json").string() + ": cannot write file: is a directory");
  }
  std::ofstream(dir / "plain") << "x";
  EXPECT_THROW(writeOutputFile((dir / "plain" / "result.json").string(), "{}\n"), StorageError);
  EXPECT_EQ(temporaries(dir), std::vector<std::string>{});
  writeOutputFile((dir / "ok.json").string(), "{}\n");
  EXPECT_EQ(temporaries(dir), std::vector<std::string>{});
  std::ifstream in(dir / "ok.json");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "{}\n");
}

// docs/outputs.md's tables are `stairlab outputs --markdown`, verbatim.
TEST(OutputFields, DocTablesAreGeneratedFromTheLists) {
  std::ifstream in(std::string(STAIRLAB_SOURCE_DIR) + "/docs/outputs.md");
  const std::string doc((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(doc.find(outputsMarkdown()), std::string::npos)
      << "docs/outputs.md: regenerate with scripts/doc_tables.py";
}

TEST(OutputFields, DomainsReadAsIntervals) {
  EXPECT_EQ(domainText(nonNegative()), "[0, ∞)");
  EXPECT_EQ(domainText(positive(3600)), "(0, 3600]");
  EXPECT_EQ(domainText(interval(0, 1)), "[0, 1]");
  EXPECT_EQ(domainText(Domain{}), "");
}

}  // namespace
}  // namespace stairlab
