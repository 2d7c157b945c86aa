// libFuzzer harness of procman's message handling: the deputy's orders (PROCMAN_ORDER, decoded
// and applied to a process table, as mpcde-deputy does, with process events in between) and the
// CLI's statuses (PROCMAN_STATUS, decoded and tabled, as mpcde-procman does). Records
// (records.hpp) on three channels: 0 an order's bytes; 1 a process event [command, exit code or
// signal, milliseconds to advance / 10]; 2 a status's bytes. Besides the sanitizers' findings it
// aborts when the table's state breaks its own rules: a running command without a process, one
// stopped with a process, a state that is none of the states. `fuzz_procman --write-seeds DIR`
// writes its starting corpus.
#include "mpcde/procman_status_t.hpp"
#include "mpcde/procman/process_table.hpp"
#include "mpcde/procman/status_table.hpp"
#include "mpcde/procman_order_t.hpp"
#include "mpcde/runtime/decoding.hpp"
#include "records.hpp"
#include "seed_corpus.hpp"

#include <sys/wait.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <string>
#include <vector>

namespace {

using namespace mpcde::procman;

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "fuzz procman: %s\n", what.c_str());
  std::abort();
}

std::vector<CommandSpec> commands() {
  std::vector<CommandSpec> specs(3);
  const char* names[] = {"mapper", "planner", "bridge"};
  for (std::size_t i = 0; i < specs.size(); ++i) {
    specs[i].name = names[i];
    specs[i].exec = "/bin/true";
    specs[i].group = i < 2 ? "flight" : "";
    specs[i].may_finish = i == 2;
    specs[i].respawn_backoff = {0.1, 2.0, 2.0};
    specs[i].stop_grace_s = 0.5;
  }
  return specs;
}

void check_table(const ProcessTable& table) {
  for (std::size_t i = 0; i < table.size(); ++i) {
    const Command& c = table.command(i);
    const bool has_process = c.pid > 0;
    switch (c.state) {
      case mpcde::process_status_t::STATE_RUNNING:
      case mpcde::process_status_t::STATE_STOPPING:
        if (!has_process) fail(c.spec.name + " is " + state_name(c.state) + " without a process");
        break;
      case mpcde::process_status_t::STATE_STOPPED:
      case mpcde::process_status_t::STATE_BACKOFF:
      case mpcde::process_status_t::STATE_FAILED:
        if (has_process) fail(c.spec.name + " is " + state_name(c.state) + " with a process");
        break;
      default:
        fail(c.spec.name + " is in no state (" + std::to_string(c.state) + ")");
    }
    table.status(i);
  }
}

// Seeds: every action on every kind of target, with exits and time between, and the statuses
// of a table that went through them.
void write_seeds(const std::string& dir) {
  const char* targets[] = {"", "mapper", "flight", "bridge", "nothing"};
  int file = 0;
  for (int8_t action = 1; action <= 4; ++action) {
    std::string seed;
    for (const char* target : targets) {
      mpcde::procman_order_t order{};
      order.utime = 1000000 * file;
      order.action = action;
      order.target = target;
      mpcde::fuzz::append_record(seed, 0, mpcde::encode_message(order));
      mpcde::fuzz::append_record(seed, 1, {uint8_t(file), uint8_t(action == 3 ? 9 : 1), 30});
      mpcde::procman_status_t status{};
      status.utime = order.utime;
      status.deputy = "drone1";
      ProcessTable table(commands());
      table.start_automatic();
      for (std::size_t i = 0; i < table.size(); ++i) status.commands.push_back(table.status(i));
      status.num_commands = int32_t(status.commands.size());
      mpcde::fuzz::append_record(seed, 2, mpcde::encode_message(status));
    }
    mpcde::fuzz::write_file(dir + "/seed" + std::to_string(file++), seed);
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  return mpcde::fuzz::write_seeds_if_asked(argc, argv, [](const mpcde::fuzz::SeedRequest& request) { write_seeds(request.dir); });
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  ProcessTable table(commands());
  Clock::time_point now = Clock::time_point(std::chrono::seconds(1000));
  int next_pid = 100;
  std::deque<mpcde::procman_status_t> statuses;
  auto act = [&] {
    for (const Action& a : table.take_actions(now)) {
      if (a.kind == Action::Kind::kSpawn) table.on_spawned(a.command, next_pid++, now);
    }
  };
  table.start_automatic();
  act();
  for (const mpcde::fuzz::Record& r : mpcde::fuzz::split_records(data, size, 3)) {
    if (r.channel == 0) {
      if (const auto order = mpcde::decode_message<mpcde::procman_order_t>(r.data, r.size)) {
        table.apply(*order, now);
      }
    } else if (r.channel == 1 && r.size >= 3) {
      const std::size_t i = r.data[0] % table.size();
      if (table.command(i).pid > 0) {
        const int code = r.data[1];
        const int wait_status = code < 64 ? W_EXITCODE(code, 0) : W_EXITCODE(0, code % 32);
        table.on_exited(i, wait_status, now);
      }
      now += std::chrono::milliseconds(10 * r.data[2]);
    } else if (r.channel == 2) {
      if (const auto status = mpcde::decode_message<mpcde::procman_status_t>(r.data, r.size)) {
        statuses.push_back(*status);
        if (statuses.size() > 4) statuses.pop_front();
        format_status_table({statuses.begin(), statuses.end()});
      }
    }
    act();
    check_table(table);
  }
  return 0;
}
