// pkc-bench as a user runs it: one quick run writes every benchmark's table, data and figures,
// no method fails on the quick trajectories, and bad arguments are refused before anything runs.
// Timings are not checked: they belong to the benchmark, not to pass or fail.

#include "tests/support/run_command.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace pkc::bench {
namespace {

namespace fs = std::filesystem;
using test::CommandResult;
using test::run_command;

const std::string kBench = PKC_BENCH_EXECUTABLE;

std::string read_text(const fs::path& file)
{
  std::ifstream in(file);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  [[nodiscard]] int column(const std::string& name) const
  {
    for (std::size_t c = 0; c < header.size(); ++c) {
      if (header[c] == name) {
        return static_cast<int>(c);
      }
    }
    return -1;
  }
  [[nodiscard]] double number(std::size_t row, int column) const
  {
    return std::strtod(rows[row][static_cast<std::size_t>(column)].c_str(), nullptr);
  }
};

Csv read_csv(const fs::path& file)
{
  Csv csv;
  std::ifstream in(file);
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream fields(line);
    for (std::string cell; std::getline(fields, cell, ',');) {
      cells.push_back(cell);
    }
    if (first) {
      csv.header = cells;
      first = false;
    } else {
      csv.rows.push_back(cells);
    }
  }
  return csv;
}

void expect_every_table_and_the_files_it_names(const fs::path& dir)
{
  const std::string summary = read_text(dir / "summary.md");
  EXPECT_NE(summary.find("Machine: "), std::string::npos);
  for (const char* heading : {"### B1 ", "### B2 ", "### B3 ", "### B4 "}) {
    EXPECT_NE(summary.find(heading), std::string::npos) << heading;
  }
  for (const char* file : {"b1_random_trajectories.csv", "b2_obstacle_gradients.csv", "b3_manipulability.csv",
                           "b3_solve_times.csv", "b4_smoothness.csv", "b4_variants.csv", "b4_weight_sweep.csv",
                           "b3_manipulability.svg", "b3_joint4.svg", "b3_solve_times.svg", "b4_collision_cost.svg",
                           "b4_joint4_velocity.svg", "b4_jerk_vs_clearance.svg"}) {
    EXPECT_NE(summary.find(std::string("`") + file + "`"), std::string::npos) << file << " is not named";
    EXPECT_TRUE(fs::is_regular_file(dir / file)) << file;
  }
  EXPECT_EQ(read_text(dir / "b3_manipulability.svg").rfind("<svg", 0), 0U);
}

// Every row's values belong to its t: every trace is sampled at t = 0 (the start, m0 for all),
// 1 ms, ..., 6 s, so no series ends a row early or runs one sample ahead.
void expect_b3_traces_sampled_at_the_same_times(const fs::path& dir)
{
  const Csv csv = read_csv(dir / "b3_manipulability.csv");
  ASSERT_EQ(csv.rows.size(), 6001U);
  const int t = csv.column("t");
  const int m_rmrc = csv.column("m_rmrc");
  const int m_pkc = csv.column("m_pkc");
  ASSERT_TRUE(t >= 0 && m_rmrc >= 0 && m_pkc >= 0);
  EXPECT_EQ(csv.number(0, t), 0.0);
  EXPECT_EQ(csv.rows[0][static_cast<std::size_t>(m_pkc)], csv.rows[0][static_cast<std::size_t>(m_rmrc)]);
  EXPECT_EQ(csv.number(6000, t), 6.0);
  EXPECT_EQ(csv.rows[6000].size(), csv.header.size());
  EXPECT_FALSE(csv.rows[6000].back().empty());
}

// --quick: one run of 61 solves (cycle 0, the pre-motion plan, and the MPC cycles 1..60).
void expect_b3_solve_times_per_repetition_and_cycle(const fs::path& dir)
{
  const Csv csv = read_csv(dir / "b3_solve_times.csv");
  ASSERT_EQ(csv.header.size(), 6U);
  EXPECT_EQ(csv.header[0], "repeat");
  EXPECT_EQ(csv.header[1], "cycle");
  ASSERT_EQ(csv.rows.size(), 61U);
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    EXPECT_EQ(csv.number(r, 0), 0.0);
    EXPECT_EQ(csv.number(r, 1), static_cast<double>(r));
  }
}

void expect_b3_tables_to_give_the_pre_motion_plan_no_deadline(const fs::path& dir)
{
  const std::string summary = read_text(dir / "summary.md");
  // The pre-motion plan has no deadline, and 60 cycles are too few for a p99 (it would be the maximum).
  const std::size_t row = summary.find("in-house SQP, PKC (shifted warm start), incl. the pre-motion plan");
  ASSERT_NE(row, std::string::npos);
  const std::string line = summary.substr(row, summary.find('\n', row) - row);
  EXPECT_NE(line.find("| n/a "), std::string::npos) << line;
  EXPECT_EQ(line.find(" %"), std::string::npos) << line;
}

// NLopt counts function evaluations, not iterations: the table and the CSV say so.
void expect_slsqp_evaluations_labelled_as_such(const fs::path& dir)
{
  const Csv csv = read_csv(dir / "b1_random_trajectories.csv");
  EXPECT_GE(csv.column("shooting_slsqp_evaluations"), 0);
  EXPECT_LT(csv.column("shooting_slsqp_iterations"), 0);
  EXPECT_GE(csv.column("shooting_iterations"), 0);
  const std::string summary = read_text(dir / "summary.md");
  const std::size_t row = summary.find("| shooting, NLopt SLSQP (same gradients)");
  ASSERT_NE(row, std::string::npos);
  EXPECT_NE(summary.substr(row, summary.find('\n', row) - row).find(" evals "), std::string::npos);
}

// NaN in a *_L_impr column marks a failed solve.
void expect_every_b1_method_solved_every_trajectory(const fs::path& dir)
{
  const Csv csv = read_csv(dir / "b1_random_trajectories.csv");
  ASSERT_EQ(csv.rows.size(), 5U);  // --quick: trajectories 0..4
  ASSERT_GE(csv.column("asc_guess_L_impr"), 0);
  int scored = 0;
  for (std::size_t c = 0; c < csv.header.size(); ++c) {
    const std::string& name = csv.header[c];
    if (name.size() < 7 || name.compare(name.size() - 7, 7, "_L_impr") != 0) {
      continue;
    }
    ++scored;
    for (std::size_t r = 0; r < csv.rows.size(); ++r) {
      EXPECT_TRUE(std::isfinite(csv.number(r, static_cast<int>(c)))) << name << " on trajectory " << r;
    }
  }
  EXPECT_EQ(scored, 7);  // the ASC guess and six methods (collocation with Euler defects included)
}

void expect_forward_differences_to_reach_the_analytic_objective(const fs::path& dir)
{
  const Csv csv = read_csv(dir / "b2_obstacle_gradients.csv");
  ASSERT_EQ(csv.rows.size(), 4U);  // shooting and collocation, 5 iterations and to convergence
  const int limit = csv.column("iteration_limit");
  const int analytic = csv.column("objective_analytic");
  const int fd = csv.column("objective_forward_difference");
  const int iterations = csv.column("iterations_analytic");
  ASSERT_TRUE(limit >= 0 && analytic >= 0 && fd >= 0 && iterations >= 0);
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    EXPECT_NEAR(csv.number(r, fd), csv.number(r, analytic), 1e-3 * csv.number(r, analytic)) << csv.rows[r][0];
    EXPECT_LE(csv.number(r, iterations), csv.number(r, limit)) << csv.rows[r][0];
  }
}

// Every B4 motion is scored as a whole: it ran to T (a motion that stops early would be scored on
// its beginning only), none of its 39 solves (38 MPC cycles and the pre-motion plan) failed, and L
// is 20 L_CA + L_u whatever w_u the run used.
void expect_b4_motion_completed_and_scored_at_the_spec_weights(const Csv& csv, std::size_t row, int solves)
{
  const std::string& name = csv.rows[row][0];
  EXPECT_EQ(csv.number(row, csv.column("completed")), 1.0) << name;
  EXPECT_EQ(csv.number(row, csv.column("failed_cycles")), 0.0) << name;
  EXPECT_EQ(csv.number(row, csv.column("solves")), solves) << name;
  const double l_ca = csv.number(row, csv.column("L_CA"));
  const double l_u = csv.number(row, csv.column("L_u"));
  EXPECT_NEAR(csv.number(row, csv.column("L")), 20.0 * l_ca + l_u, 1e-9 * (20.0 * l_ca + l_u)) << name;
}

// The variants of benchmarks.md beside RMRC, which passes the obstacle at -0.120 m (scenarios.md)
// on both levels and has no control cost; only the variants with joint-acceleration rows count
// how often those rows reach their bound (-1: no such rows).
void expect_b4_variants_beside_rmrc(const fs::path& dir)
{
  const Csv csv = read_csv(dir / "b4_variants.csv");
  ASSERT_EQ(csv.header.size(), 12U);
  ASSERT_EQ(csv.rows.size(), 5U);
  const std::vector<std::string> variants = {"rmrc_velocity", "rmrc_acceleration", "pkc_velocity", "damped_velocity",
                                             "pkc_acceleration"};
  const int distance = csv.column("min_distance");
  const int at_limit = csv.column("acceleration_rows_at_limit");
  ASSERT_TRUE(distance >= 0 && at_limit >= 0 && csv.column("completed") >= 0 && csv.column("L") >= 0);
  for (std::size_t r = 0; r < variants.size(); ++r) {
    ASSERT_EQ(csv.rows[r][0], variants[r]);
    expect_b4_motion_completed_and_scored_at_the_spec_weights(csv, r, r < 2 ? 0 : 39);
  }
  for (std::size_t r = 0; r < 2; ++r) {
    EXPECT_NEAR(csv.number(r, distance), -0.120, 5e-4) << csv.rows[r][0];
    EXPECT_EQ(csv.number(r, csv.column("L_u")), 0.0) << csv.rows[r][0];
  }
  EXPECT_EQ(csv.number(2, at_limit), -1.0);
  EXPECT_GE(csv.number(3, at_limit), 0.0);
  EXPECT_GE(csv.number(4, at_limit), 0.0);
  EXPECT_EQ(csv.number(3, csv.column("control_weight")), 0.1);
  const std::string summary = read_text(dir / "summary.md");
  for (const char* text : {"| RMRC, velocity level (u = 0) ", "| L = 20 L_CA + L_u ", "| completed ",
                           "Run without the rows, it executes"}) {
    EXPECT_NE(summary.find(text), std::string::npos) << text;
  }
}

// Both levels over the same weights w_u; at the smallest both keep clear of the obstacle, so the
// levels meet at equal clearance and the summary compares them there.
void expect_b4_weight_sweep_over_both_levels(const fs::path& dir)
{
  const Csv csv = read_csv(dir / "b4_weight_sweep.csv");
  ASSERT_EQ(csv.header.size(), 12U);
  const std::vector<double> weights = {1.0, 0.3, 0.1, 0.03, 0.01, 0.003, 0.001};
  ASSERT_EQ(csv.rows.size(), 2 * weights.size());
  const int weight = csv.column("control_weight");
  const int distance = csv.column("min_distance");
  ASSERT_TRUE(weight >= 0 && distance >= 0 && csv.column("rms_jerk") >= 0 && csv.column("max_abs_qdd") >= 0);
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    EXPECT_EQ(csv.rows[r][0], r % 2 == 0 ? "velocity" : "acceleration") << r;
    EXPECT_EQ(csv.number(r, weight), weights[r / 2]) << r;
    EXPECT_GE(csv.number(r, csv.column("acceleration_rows_at_limit")), 0.0) << r;
    expect_b4_motion_completed_and_scored_at_the_spec_weights(csv, r, 39);
  }
  EXPECT_GT(csv.number(csv.rows.size() - 2, distance), 0.0);
  EXPECT_GT(csv.number(csv.rows.size() - 1, distance), 0.0);
  const std::string summary = read_text(dir / "summary.md");
  const std::size_t table = summary.find("| w_u (acceleration / velocity) ");
  ASSERT_NE(table, std::string::npos);
  const std::size_t first_row = summary.find('\n', summary.find('\n', table) + 1) + 1;
  EXPECT_EQ(summary.compare(first_row, 2, "| "), 0) << "no acceleration-level point keeps clear";
}

// One quick run (10-20 s) checked three ways; each test is a process of its own under CTest.
TEST(PkcBench, AQuickRunWritesEveryBenchmarkAndNoMethodFails)
{
  const fs::path dir = fs::temp_directory_path() / ("pkc_bench_quick_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const CommandResult run = run_command(kBench + " --quick --out " + dir.string());
  ASSERT_EQ(run.exit_status, 0) << run.output;
  expect_every_table_and_the_files_it_names(dir);
  expect_every_b1_method_solved_every_trajectory(dir);
  expect_forward_differences_to_reach_the_analytic_objective(dir);
  expect_b3_traces_sampled_at_the_same_times(dir);
  expect_b3_solve_times_per_repetition_and_cycle(dir);
  expect_b3_tables_to_give_the_pre_motion_plan_no_deadline(dir);
  expect_slsqp_evaluations_labelled_as_such(dir);
  expect_b4_variants_beside_rmrc(dir);
  expect_b4_weight_sweep_over_both_levels(dir);
  fs::remove_all(dir);
}

// Every method reuses its problem and solver for all trajectories and repeats: a solve that
// depended on what the objects solved before would give repeats that differ, which B1 counts
// as a failure (NaN). Trajectory 1's first solve follows trajectory 0's, its second its own.
TEST(PkcBench, RepeatedB1SolvesReturnTheSameControls)
{
  const fs::path dir = fs::temp_directory_path() / ("pkc_bench_repeat_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const CommandResult run = run_command(kBench + " --bench B1 --seeds 0,1 --repeat 2 --out " + dir.string());
  ASSERT_EQ(run.exit_status, 0) << run.output;
  EXPECT_NE(read_text(dir / "summary.md").find("the median of 2 solves"), std::string::npos);
  const Csv csv = read_csv(dir / "b1_random_trajectories.csv");
  ASSERT_EQ(csv.rows.size(), 2U);
  int scored = 0;
  for (std::size_t c = 0; c < csv.header.size(); ++c) {
    const std::string& name = csv.header[c];
    if (name.size() > 7 && name.compare(name.size() - 7, 7, "_L_impr") == 0 && name != "asc_guess_L_impr") {
      ++scored;
      for (std::size_t r = 0; r < csv.rows.size(); ++r) {
        EXPECT_TRUE(std::isfinite(csv.number(r, static_cast<int>(c)))) << name << " on row " << r;
      }
    }
  }
  EXPECT_EQ(scored, 6);
  fs::remove_all(dir);
}

TEST(PkcBench, AnUnknownBenchmarkIsRefusedBeforeAnyRuns)
{
  const fs::path dir = fs::temp_directory_path() / ("pkc_bench_arguments_" + std::to_string(getpid()));
  const CommandResult r = run_command(kBench + " --bench B1,B5 --out " + dir.string());
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_NE(r.output.find("pkc-bench: unknown benchmark B5"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("B1 took"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "summary.md"));
  fs::remove_all(dir);
}

TEST(PkcBench, HelpListsTheOptionsAndAnUnknownOptionExitsWithTwo)
{
  const CommandResult help = run_command(kBench + " --help");
  EXPECT_EQ(help.exit_status, 0);
  for (const char* option : {"--bench", "--methods", "--seeds", "--repeat", "--quick", "--out"}) {
    EXPECT_NE(help.output.find(option), std::string::npos) << option;
  }
  const CommandResult bad = run_command(kBench + " --frobnicate");
  EXPECT_EQ(bad.exit_status, 2);
  EXPECT_NE(bad.output.find("unknown option --frobnicate"), std::string::npos) << bad.output;
}

// Each of `arguments` is refused with exit status 2 and `message`, before any benchmark runs.
void expect_refused(const std::vector<std::string>& arguments, const std::string& message)
{
  const fs::path dir = fs::temp_directory_path() / ("pkc_bench_refused_" + std::to_string(getpid()));
  for (const std::string& a : arguments) {
    const CommandResult r = run_command(kBench + " " + a + " --out " + dir.string());
    EXPECT_EQ(r.exit_status, 2) << a << "\n" << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << a << "\n" << r.output;
    EXPECT_EQ(r.output.find(" took "), std::string::npos) << a << "\n" << r.output;
  }
  EXPECT_FALSE(fs::exists(dir / "summary.md"));
  fs::remove_all(dir);
}

TEST(PkcBench, AnOptionsValueIsNeverTheNextOption)
{
  expect_refused({"--repeat --quick", "--seeds --quick"}, "needs a value");
  const CommandResult out = run_command(kBench + " --out --quick");
  EXPECT_EQ(out.exit_status, 2) << out.output;
  EXPECT_NE(out.output.find("pkc-bench: --out needs a value"), std::string::npos) << out.output;
  EXPECT_FALSE(fs::exists("--quick"));
  const CommandResult last = run_command(kBench + " --quick --repeat");
  EXPECT_EQ(last.exit_status, 2) << last.output;
  EXPECT_NE(last.output.find("pkc-bench: --repeat needs a value"), std::string::npos) << last.output;
}

TEST(PkcBench, RepeatTakesOnlyAPositiveWholeNumber)
{
  expect_refused({"--repeat 0", "--repeat -4", "--repeat abc", "--repeat 3x", "--repeat ''", "--repeat 1.5",
                  "--repeat 99999999999"},
                 "--repeat takes a whole number");
}

TEST(PkcBench, SeedsAreIndicesOrAscendingRangesWithNothingElse)
{
  expect_refused({"--seeds 1x", "--seeds 3-5-7", "--seeds 5-2,3", "--seeds ''", "--seeds 1,,2", "--seeds 3,",
                  "--seeds 50", "--seeds 0-50", "--seeds 0-2147483647", "--seeds 0-99999999999999999999",
                  "--seeds -3", "--seeds +3", "--seeds ' 3'"},
                 "--seeds takes indices 0..49");
}

TEST(PkcBench, UnknownOrNoMethodsAndBenchmarksAreRefused)
{
  expect_refused({"--methods shooting,colocation", "--methods ''", "--methods shooting,"}, "pkc-bench: unknown method");
  expect_refused({"--bench b1", "--bench ''", "--bench B1,,B2"}, "pkc-bench: unknown benchmark");
}

TEST(PkcBench, AnUnwritableOutputFolderFailsBeforeAnyRuns)
{
  const CommandResult r = run_command(kBench + " --bench B1 --seeds 0 --out /proc/self");
  EXPECT_EQ(r.exit_status, 1) << r.output;
  EXPECT_NE(r.output.find("pkc-bench: cannot write /proc/self/summary.md"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("B1 took"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("Results written"), std::string::npos) << r.output;
}

// The cheapest run that writes a file: B1, one trajectory, the shooting methods. Its CSV cannot
// be written where a folder has the file's name. --quick stands for seeds 0-4 only where no
// --seeds is given, before or after it.
TEST(PkcBench, AFileThatCannotBeWrittenIsNamedAndFailsTheRun)
{
  const fs::path dir = fs::temp_directory_path() / ("pkc_bench_unwritable_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "b1_random_trajectories.csv");
  const CommandResult r = run_command(kBench + " --seeds 0 --quick --bench B1 --methods shooting --out " + dir.string());
  EXPECT_EQ(r.exit_status, 1) << r.output;
  EXPECT_NE(r.output.find("pkc-bench: cannot write " + (dir / "b1_random_trajectories.csv").string()), std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("Results written"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(PkcBench, ExplicitSeedsWinOverQuickInEitherOrder)
{
  const fs::path dir = fs::temp_directory_path() / ("pkc_bench_seeds_" + std::to_string(getpid()));
  for (const char* order : {"--seeds 3 --quick", "--quick --seeds 3"}) {
    fs::remove_all(dir);
    const CommandResult r = run_command(kBench + " " + order + " --bench B1 --methods shooting --out " + dir.string());
    ASSERT_EQ(r.exit_status, 0) << order << "\n" << r.output;
    const Csv csv = read_csv(dir / "b1_random_trajectories.csv");
    ASSERT_EQ(csv.rows.size(), 1U) << order;
    EXPECT_EQ(csv.rows[0][0], "3") << order;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pkc::bench
