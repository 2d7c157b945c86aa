#include "mpcde/procman/process_table.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <csignal>

using namespace mpcde::procman;
using mpcde::process_status_t;
using mpcde::procman_order_t;
using std::chrono::milliseconds;

namespace {

const Clock::time_point t0 = Clock::time_point(std::chrono::seconds(1000));

int killed_by(int signal) { return W_EXITCODE(0, signal); }
int exited_with(int code) { return W_EXITCODE(code, 0); }

CommandSpec spec(const std::string& name, const std::string& group = "", int start_order = 0) {
  CommandSpec s;
  s.name = name;
  s.exec = "/bin/" + name;
  s.group = group;
  s.start_order = start_order;
  s.respawn_backoff = {0.2, 5.0, 2.0};
  s.stop_signal = SIGTERM;
  s.stop_grace_s = 1.0;
  return s;
}

// Answers every spawn the table asks for at NOW with pids counting up from NEXT_PID; returns the
// names spawned, in order.
std::vector<std::string> spawn_due(ProcessTable& table, Clock::time_point now, int& next_pid) {
  std::vector<std::string> spawned;
  for (const Action& a : table.take_actions(now)) {
    EXPECT_EQ(a.kind, Action::Kind::kSpawn);
    table.on_spawned(a.command, next_pid++, now);
    spawned.push_back(table.command(a.command).spec.name);
  }
  return spawned;
}

std::size_t index_of(const ProcessTable& table, const std::string& name) {
  return table.select(name).at(0);
}

procman_order_t order(int8_t action, const std::string& target) {
  procman_order_t o{};
  o.action = action;
  o.target = target;
  return o;
}

class procman_process_table : public testing::Test {
 protected:
  // A table of SPECS, every one of them spawned and running.
  void start_all(const std::vector<CommandSpec>& specs) {
    table = ProcessTable(specs);
    table.start_automatic();
    spawn_due(table, t0, next_pid);
  }
  int8_t state(const std::string& name) const { return table.command(index_of(table, name)).state; }

  ProcessTable table{{}};
  int next_pid = 100;
};

}  // namespace

TEST_F(procman_process_table, StartsAutomaticCommandsInStartOrderThenFileOrder) {
  auto manual = spec("manual");
  manual.auto_start = false;
  ProcessTable table({spec("late", "", 10), spec("first"), manual, spec("second")});
  table.start_automatic();
  int pid = 1;
  EXPECT_EQ(spawn_due(table, t0, pid), (std::vector<std::string>{"first", "second", "late"}));
  EXPECT_EQ(table.command(index_of(table, "manual")).state, process_status_t::STATE_STOPPED);
  EXPECT_EQ(table.find_pid(3), index_of(table, "late"));
}

TEST_F(procman_process_table, SelectsACommandAGroupOrAll) {
  ProcessTable table({spec("a", "perception"), spec("b", "control"), spec("c", "perception")});
  EXPECT_EQ(table.select("b"), (std::vector<std::size_t>{1}));
  EXPECT_EQ(table.select("perception"), (std::vector<std::size_t>{0, 2}));
  EXPECT_EQ(table.select(""), (std::vector<std::size_t>{0, 1, 2}));
  EXPECT_TRUE(table.select("nosuch").empty());
}

TEST_F(procman_process_table, CrashRespawnsAfterAGrowingBackoff) {
  start_all({spec("a")});
  const auto a = index_of(table, "a");
  EXPECT_EQ(table.on_exited(a, killed_by(SIGKILL), t0 + milliseconds(500)), 0.2);
  EXPECT_EQ(table.command(a).state, process_status_t::STATE_BACKOFF);
  EXPECT_EQ(table.command(a).exit_code, -SIGKILL);
  EXPECT_EQ(table.command(a).pid, 0);
  EXPECT_EQ(table.next_deadline(), t0 + milliseconds(700));
  EXPECT_TRUE(table.take_actions(t0 + milliseconds(699)).empty());
  EXPECT_EQ(spawn_due(table, t0 + milliseconds(700), next_pid), std::vector<std::string>{"a"});
  EXPECT_EQ(table.command(a).restarts, 1);

  EXPECT_EQ(table.on_exited(a, exited_with(1), t0 + milliseconds(800)), 0.4);
  EXPECT_EQ(table.command(a).exit_code, 1);
  spawn_due(table, t0 + milliseconds(1200), next_pid);
  EXPECT_EQ(table.command(a).restarts, 2);
  // After a stable run the series starts again.
  EXPECT_EQ(table.on_exited(a, exited_with(1), t0 + std::chrono::seconds(20)), 0.2);
}

TEST_F(procman_process_table, AnExitNobodyOrderedIsRespawnedWhateverItsCode) {
  // A flight module that exits 0 on its own has stopped flying all the same.
  start_all({spec("a")});
  EXPECT_EQ(table.on_exited(0, exited_with(0), t0 + milliseconds(10)), 0.2);
  EXPECT_EQ(state("a"), process_status_t::STATE_BACKOFF);
  EXPECT_EQ(table.take_actions(t0 + milliseconds(210)).size(), 1u);
}

TEST_F(procman_process_table, ACleanExitOfACommandThatMayFinishIsNotRespawned) {
  auto job = spec("a");
  job.may_finish = true;
  start_all({job});
  EXPECT_EQ(table.on_exited(0, exited_with(0), t0 + milliseconds(10)), std::nullopt);
  EXPECT_EQ(state("a"), process_status_t::STATE_STOPPED);
  EXPECT_EQ(table.next_deadline(), std::nullopt);
  EXPECT_TRUE(table.take_actions(t0 + std::chrono::seconds(60)).empty());
}

TEST_F(procman_process_table, WithoutAutoRespawnACrashIsFinal) {
  auto once = spec("once");
  once.auto_respawn = false;
  start_all({once});
  EXPECT_EQ(table.on_exited(0, exited_with(3), t0), std::nullopt);
  EXPECT_EQ(state("once"), process_status_t::STATE_FAILED);
  EXPECT_EQ(table.command(0).exit_code, 3);
}

TEST_F(procman_process_table, SpawnFailureIsFinal) {
  table = ProcessTable({spec("a")});
  table.start(0);
  ASSERT_EQ(table.take_actions(t0).size(), 1u);
  table.on_spawn_failed(0);
  EXPECT_EQ(state("a"), process_status_t::STATE_FAILED);
  EXPECT_EQ(table.command(0).exit_code, 127);
  EXPECT_EQ(table.next_deadline(), std::nullopt);
}

TEST_F(procman_process_table, StopSignalsThenKillsAfterTheGrace) {
  start_all({spec("a")});
  table.stop(0, t0);
  EXPECT_EQ(state("a"), process_status_t::STATE_STOPPING);
  auto actions = table.take_actions(t0);
  ASSERT_EQ(actions.size(), 1u);
  EXPECT_EQ(actions[0].kind, Action::Kind::kSignal);
  EXPECT_EQ(actions[0].signal, SIGTERM);
  EXPECT_TRUE(table.take_actions(t0 + milliseconds(999)).empty());
  EXPECT_EQ(table.next_deadline(), t0 + std::chrono::seconds(1));
  actions = table.take_actions(t0 + std::chrono::seconds(1));
  ASSERT_EQ(actions.size(), 1u);
  EXPECT_EQ(actions[0].signal, SIGKILL);
  EXPECT_TRUE(table.take_actions(t0 + std::chrono::seconds(2)).empty()) << "SIGKILL is sent once";
  EXPECT_EQ(table.on_exited(0, killed_by(SIGKILL), t0 + std::chrono::seconds(1)), std::nullopt);
  EXPECT_EQ(state("a"), process_status_t::STATE_STOPPED);
  EXPECT_EQ(table.command(0).restarts, 0);
}

TEST_F(procman_process_table, StopDuringBackoffCancelsTheRespawn) {
  start_all({spec("a")});
  table.on_exited(0, killed_by(SIGSEGV), t0);
  table.stop(0, t0);
  EXPECT_EQ(state("a"), process_status_t::STATE_STOPPED);
  EXPECT_TRUE(table.take_actions(t0 + std::chrono::seconds(10)).empty());
}

TEST_F(procman_process_table, StartDuringBackoffIsImmediateAndForgivesCrashes) {
  start_all({spec("a")});
  table.on_exited(0, killed_by(SIGSEGV), t0);
  spawn_due(table, t0 + milliseconds(200), next_pid);
  EXPECT_EQ(table.on_exited(0, killed_by(SIGSEGV), t0 + milliseconds(300)), 0.4);
  table.start(0);
  EXPECT_EQ(spawn_due(table, t0 + milliseconds(300), next_pid), std::vector<std::string>{"a"});
  EXPECT_EQ(table.on_exited(0, killed_by(SIGSEGV), t0 + milliseconds(400)), 0.2);
}

TEST_F(procman_process_table, RestartStopsThenStartsWithoutCountingARespawn) {
  start_all({spec("a")});
  const int old_pid = table.command(0).pid;
  table.restart(0, t0);
  EXPECT_EQ(table.take_actions(t0).at(0).kind, Action::Kind::kSignal);
  table.on_exited(0, killed_by(SIGTERM), t0 + milliseconds(50));
  EXPECT_EQ(spawn_due(table, t0 + milliseconds(50), next_pid), std::vector<std::string>{"a"});
  EXPECT_NE(table.command(0).pid, old_pid);
  EXPECT_EQ(state("a"), process_status_t::STATE_RUNNING);
  EXPECT_EQ(table.command(0).restarts, 0);
}

TEST_F(procman_process_table, StopOrderForAGroupLeavesTheOthersRunning) {
  start_all({spec("a", "perception"), spec("b", "control"), spec("c", "perception")});
  EXPECT_EQ(table.apply(order(procman_order_t::ACTION_STOP, "perception"), t0), OrderOutcome::kApplied);
  for (const Action& a : table.take_actions(t0)) {
    EXPECT_EQ(a.kind, Action::Kind::kSignal);
    table.on_exited(a.command, killed_by(a.signal), t0);
  }
  EXPECT_EQ(state("a"), process_status_t::STATE_STOPPED);
  EXPECT_EQ(state("c"), process_status_t::STATE_STOPPED);
  EXPECT_EQ(state("b"), process_status_t::STATE_RUNNING);
  EXPECT_EQ(table.status(index_of(table, "a")).exit_code, -SIGTERM);
  EXPECT_EQ(table.status(index_of(table, "a")).group, "perception");

  EXPECT_EQ(table.apply(order(procman_order_t::ACTION_START, "nosuch"), t0), OrderOutcome::kUnknownTarget);
  EXPECT_EQ(table.apply(order(42, "a"), t0), OrderOutcome::kUnknownAction);
  EXPECT_EQ(table.apply(order(procman_order_t::ACTION_START, ""), t0), OrderOutcome::kApplied);
  EXPECT_EQ(spawn_due(table, t0, next_pid), (std::vector<std::string>{"a", "c"}));
}

TEST_F(procman_process_table, ExitStopsEverythingAndRefusesStarts) {
  start_all({spec("a"), spec("b")});
  table.on_exited(1, killed_by(SIGSEGV), t0);  // b waits in BACKOFF
  EXPECT_EQ(table.apply(order(procman_order_t::ACTION_EXIT, ""), t0), OrderOutcome::kApplied);
  EXPECT_EQ(state("b"), process_status_t::STATE_STOPPED);
  EXPECT_FALSE(table.finished()) << "a still runs";
  EXPECT_EQ(table.apply(order(procman_order_t::ACTION_START, "b"), t0), OrderOutcome::kShuttingDown);
  const auto actions = table.take_actions(t0 + std::chrono::seconds(5));
  ASSERT_EQ(actions.size(), 2u);  // the stop signal, and SIGKILL as the grace is over
  table.on_exited(0, killed_by(SIGKILL), t0 + std::chrono::seconds(5));
  EXPECT_TRUE(table.finished());
}

TEST_F(procman_process_table, ACommandSilentOnItsLivenessChannelIsKilledAndRespawnedAsACrash) {
  auto watched = spec("watched");
  watched.liveness_channel = "STATUS_WATCHED";
  watched.liveness_timeout_s = 1.0;
  start_all({watched, spec("free")});
  const std::size_t w = index_of(table, "watched");
  const int pid = table.command(w).pid;
  // Heard at 0.8 s: alive until 1.8 s; what is heard on another channel does not count.
  table.on_heard("STATUS_WATCHED", t0 + milliseconds(800));
  table.on_heard("STATUS_OTHER", t0 + milliseconds(1700));
  EXPECT_TRUE(table.take_actions(t0 + milliseconds(1700)).empty());
  EXPECT_EQ(table.next_deadline(), t0 + milliseconds(1800));
  const auto actions = table.take_actions(t0 + milliseconds(1800));
  ASSERT_EQ(actions.size(), 1u);
  EXPECT_EQ(actions[0].command, w);
  EXPECT_EQ(actions[0].kind, Action::Kind::kSignal);
  EXPECT_EQ(actions[0].signal, SIGKILL);
  EXPECT_NE(actions[0].why.find("nothing on STATUS_WATCHED"), std::string::npos) << actions[0].why;
  EXPECT_TRUE(table.take_actions(t0 + milliseconds(2500)).empty()) << "killed once";
  // Its death is a crash: back-off, respawn, one restart; the rule starts again from the spawn.
  ASSERT_TRUE(table.on_exited(w, killed_by(SIGKILL), t0 + milliseconds(1810)));
  EXPECT_EQ(state("watched"), process_status_t::STATE_BACKOFF);
  EXPECT_EQ(spawn_due(table, t0 + milliseconds(2100), next_pid), (std::vector<std::string>{"watched"}));
  EXPECT_NE(table.command(w).pid, pid);
  EXPECT_EQ(table.command(w).restarts, 1);
  EXPECT_TRUE(table.take_actions(t0 + milliseconds(3000)).empty());
  EXPECT_EQ(table.take_actions(t0 + milliseconds(3100)).size(), 1u) << "silent again for 1 s";
  EXPECT_EQ(state("free"), process_status_t::STATE_RUNNING) << "no rule, never killed";
}
