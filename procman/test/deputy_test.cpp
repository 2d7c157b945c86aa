// End to end: the real mpcde-deputy and mpcde-procman binaries on a udpm bus of each test's own.
#include "deputy_harness.hpp"

#include "mpcde/procman/wall_clock.hpp"
#include "mpcde/procman_order_t.hpp"
#include "mpcde/runtime/channels.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <memory>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

using mpcde::procman_status_t;
using mpcde::process_status_t;
using mpcde::procman_order_t;
using namespace procman_test;

namespace {

const milliseconds kPatience(5000);  // for anything the deputy does within a few hundred ms

// True when COMMAND is running, under a pid other than NOT_PID.
std::function<bool(const procman_status_t&)> running(const std::string& command, int not_pid = 0) {
  return [=](const procman_status_t& s) {
    const auto* c = find(s, command);
    return c && c->state == process_status_t::STATE_RUNNING && c->pid != not_pid;
  };
}

std::function<bool(const procman_status_t&)> in_state(const std::string& command, int8_t state) {
  return [=](const procman_status_t& s) {
    const auto* c = find(s, command);
    return c && c->state == state;
  };
}

// True when neither the process PID nor anything of its process group is left.
// True when no live process is left in the process group PGID. Zombies do not count: killed
// grandchildren are reparented to PID 1, which reaps them when it gets round to it.
bool process_group_gone(int pgid) {
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    std::ifstream stat(entry.path() / "stat");
    std::string text;
    if (!std::getline(stat, text)) continue;
    const auto close = text.rfind(')');  // the command name may hold spaces
    if (close == std::string::npos) continue;
    std::istringstream fields(text.substr(close + 2));
    char state = 0;
    int ppid = 0, group = 0;
    fields >> state >> ppid >> group;
    if (group == pgid && state != 'Z') return false;
  }
  return true;
}

// Lines of the log at PATH that are a time-stamped "hello" on stdout.
int hellos_in_log(const std::string& path) {
  static const std::regex hello(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z stdout hello)");
  std::istringstream log(read_file(path));
  int hellos = 0;
  for (std::string line; std::getline(log, line);) hellos += std::regex_match(line, hello);
  return hellos;
}

bool eventually(const std::function<bool()>& condition) {
  for (const auto until = Clock::now() + kPatience; Clock::now() < until;) {
    if (condition()) return true;
    std::this_thread::sleep_for(milliseconds(10));
  }
  return condition();
}

std::string sleeper_command(const std::string& name, const std::string& group) {
  return "  - name: " + name + "\n    exec: sleep\n    args: [\"30\"]\n    group: " + group + "\n";
}

}  // namespace

TEST(procman_deputy, RespawnsAKilledChildWithGrowingBackoffAndExitsOnOrder) {
  TempDir dir;
  const std::string url = bus_url(7941);
  const std::string log_dir = dir.path() + "/logs";
  const std::string config = dir.write("deputy.yaml",
                                       "deputy: e2e\n"
                                       "log_dir: " + log_dir + "\n"
                                       "commands:\n"
                                       "  - name: sleeper\n"
                                       "    exec: /bin/sh\n"
                                       "    args: [\"-c\", \"echo hello; sleep 30\"]\n"
                                       "    respawn_backoff: {initial_s: 0.2, max_s: 5, factor: 2}\n"
                                       "    stop_grace_s: 1\n");
  StatusWatcher bus(url);
  Process deputy({DEPUTY_BIN, "--config", config, "--lcm-url", url}, dir.path() + "/deputy.out");

  auto status = bus.wait_for(running("sleeper"), kPatience);
  ASSERT_TRUE(status) << deputy.output();
  int pid = find(*status, "sleeper")->pid;
  EXPECT_EQ(find(*status, "sleeper")->restarts, 0);

  const std::string log = log_dir + "/sleeper.log";
  std::vector<double> respawn_delays_s;
  for (int kills = 1; kills <= 2; ++kills) {
    // Killed while it sleeps, after its hello.
    ASSERT_TRUE(eventually([&] { return hellos_in_log(log) == kills; })) << read_file(log);
    const auto killed_at = Clock::now();
    ASSERT_EQ(kill(pid, SIGKILL), 0);
    status = bus.wait_for(in_state("sleeper", process_status_t::STATE_BACKOFF), kPatience);
    ASSERT_TRUE(status) << deputy.output();
    EXPECT_EQ(find(*status, "sleeper")->exit_code, -SIGKILL);
    EXPECT_EQ(find(*status, "sleeper")->pid, 0);

    status = bus.wait_for(running("sleeper", pid), kPatience);
    ASSERT_TRUE(status) << deputy.output();
    respawn_delays_s.push_back(std::chrono::duration<double>(Clock::now() - killed_at).count());
    EXPECT_EQ(find(*status, "sleeper")->restarts, kills);
    pid = find(*status, "sleeper")->pid;
  }
  // Lower bounds only: load can lengthen a wall-clock delay, never shorten it. That the back-off
  // grows is read from the deputy's own log below.
  EXPECT_GE(respawn_delays_s[0], 0.2);
  EXPECT_GE(respawn_delays_s[1], 0.4);

  ASSERT_TRUE(eventually([&] { return hellos_in_log(log) == 3; })) << read_file(log);
  bus.send(procman_order_t::ACTION_EXIT, "");
  EXPECT_EQ(deputy.wait(kPatience), 0) << deputy.output();
  EXPECT_TRUE(eventually([&] { return process_group_gone(pid); }));

  EXPECT_NE(read_file(log).find(" deputy killed by SIGKILL; respawn in 0.20 s\n"), std::string::npos);
  EXPECT_NE(read_file(log).find(" deputy killed by SIGKILL; respawn in 0.40 s\n"), std::string::npos);
}

TEST(procman_deputy, BadConfigExitsTwoWithFileLineAndKeyAndStartsNothing) {
  TempDir dir;
  const std::string marker = dir.path() + "/started";
  const std::string config = dir.write("deputy.yaml",
                                       "deputy: bad\n"
                                       "log_dir: " + dir.path() + "/logs\n"
                                       "commands:\n"
                                       "  - name: marker\n"
                                       "    exec: /bin/sh\n"
                                       "    args: [\"-c\", \"touch " + marker + "\"]\n"
                                       "    stop_sginal: SIGTERM\n");
  const auto result = run({DEPUTY_BIN, "--config", config, "--lcm-url", bus_url(7942)},
                          dir.path() + "/deputy.out");
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(result.output, "mpcde-deputy: " + config + ":7: key 'commands[0].stop_sginal': unknown key\n");
  EXPECT_FALSE(std::filesystem::exists(marker));
  EXPECT_FALSE(std::filesystem::exists(dir.path() + "/logs"));
}

TEST(procman_deputy, CliStopsAndStartsAGroupAndEndsTheDeputy) {
  TempDir dir;
  const std::string url = bus_url(7943);
  const std::string config = dir.write("deputy.yaml", "deputy: orders\nlog_dir: " + dir.path() +
                                                          "/logs\ncommands:\n" +
                                                          sleeper_command("a", "perception") +
                                                          sleeper_command("b", "perception") +
                                                          sleeper_command("c", "control"));
  StatusWatcher bus(url);
  Process deputy({DEPUTY_BIN, "--config", config, "--lcm-url", url}, dir.path() + "/deputy.out");
  const auto all_running = [](const procman_status_t& s) {
    return running("a")(s) && running("b")(s) && running("c")(s);
  };
  ASSERT_TRUE(bus.wait_for(all_running, kPatience)) << deputy.output();

  const auto procman = [&](std::vector<std::string> args) {
    args.insert(args.begin(), {PROCMAN_BIN, "--lcm-url", url});
    return run(args, dir.path() + "/procman.out");
  };
  auto cli = procman({"stop", "perception", "--deputy", "orders"});
  EXPECT_EQ(cli.exit_code, 0) << cli.output;
  const auto status = bus.wait_for(
      [](const procman_status_t& s) {
        return in_state("a", process_status_t::STATE_STOPPED)(s) &&
               in_state("b", process_status_t::STATE_STOPPED)(s) && running("c")(s);
      },
      kPatience);
  ASSERT_TRUE(status) << deputy.output();
  EXPECT_EQ(find(*status, "a")->exit_code, -SIGINT) << "stopped by the default stop signal";
  EXPECT_EQ(find(*status, "a")->restarts, 0) << "a stop is not a crash";

  cli = procman({"status", "--deputy", "orders"});
  EXPECT_EQ(cli.exit_code, 0) << cli.output;
  EXPECT_TRUE(std::regex_search(cli.output, std::regex(R"(\norders +a +perception +STOPPED +- +SIGINT +0 )")))
      << cli.output;
  EXPECT_TRUE(std::regex_search(cli.output, std::regex(R"(\norders +c +control +RUNNING +\d+ )")))
      << cli.output;

  cli = procman({"start", "all"});
  EXPECT_EQ(cli.exit_code, 0) << cli.output;
  EXPECT_TRUE(bus.wait_for(all_running, kPatience)) << deputy.output();

  cli = procman({"stop", "nosuch", "--deputy", "orders"});
  EXPECT_EQ(cli.exit_code, 1);
  EXPECT_NE(cli.output.find("no deputy that answered has a command or group 'nosuch'"), std::string::npos)
      << cli.output;

  cli = procman({"status", "--deputy", "nobody", "--wait", "0.3"});
  EXPECT_EQ(cli.exit_code, 1);
  EXPECT_NE(cli.output.find("deputy 'nobody' did not answer within 0.3 s"), std::string::npos) << cli.output;

  cli = procman({"exit", "--deputy", "orders"});
  EXPECT_EQ(cli.exit_code, 0) << cli.output;
  EXPECT_EQ(deputy.wait(kPatience), 0) << deputy.output();
}

// The swarm's view: the deputies of several drones, each on its own bus, in one table.
TEST(procman_deputy, TheCliSpeaksToADroneByItsIdAndToTheSwarmInOneTable) {
  TempDir dir;
  constexpr int kBasePort = 7950;  // drone N's bus is kBasePort + N
  std::vector<std::unique_ptr<Process>> deputies;
  std::vector<std::unique_ptr<StatusWatcher>> buses;
  for (int drone : {1, 2}) {
    const std::string name = "drone" + std::to_string(drone);
    const std::string config = dir.write(name + ".yaml", "deputy: " + name + "\nlog_dir: " + dir.path() + "/" +
                                                             name + "\ncommands:\n" + sleeper_command("mapper", "perception"));
    buses.push_back(std::make_unique<StatusWatcher>(bus_url(kBasePort + drone)));
    deputies.push_back(std::make_unique<Process>(
        std::vector<std::string>{DEPUTY_BIN, "--config", config, "--lcm-url", bus_url(kBasePort + drone)},
        dir.path() + "/" + name + ".out"));
    ASSERT_TRUE(buses.back()->wait_for(running("mapper"), kPatience)) << deputies.back()->output();
  }
  const auto procman = [&](std::vector<std::string> args) {
    args.insert(args.begin(), {PROCMAN_BIN, "--base-port", std::to_string(kBasePort)});
    return run(args, dir.path() + "/procman.out");
  };

  auto cli = procman({"--drone", "2", "status"});
  EXPECT_EQ(cli.exit_code, 0) << cli.output;
  EXPECT_TRUE(std::regex_search(cli.output, std::regex(R"(\ndrone2 +mapper +perception +RUNNING )"))) << cli.output;
  EXPECT_EQ(cli.output.find("drone1"), std::string::npos) << "drone 1's bus is not drone 2's: " << cli.output;

  cli = procman({"--drones", "1-2", "status"});
  EXPECT_EQ(cli.exit_code, 0) << cli.output;
  EXPECT_TRUE(std::regex_search(cli.output, std::regex(
                  R"(^DEPUTY +COMMAND.*\ndrone1 +mapper +perception +RUNNING .*\ndrone2 +mapper +perception +RUNNING )")))
      << cli.output;

  // An order to the swarm reaches every drone's deputy.
  cli = procman({"--drones", "1,2", "stop", "perception"});
  EXPECT_EQ(cli.exit_code, 0) << cli.output;
  for (auto& bus : buses) {
    EXPECT_TRUE(bus->wait_for(in_state("mapper", process_status_t::STATE_STOPPED), kPatience));
  }

  // A drone whose deputy is down: the others' table, and the silent bus named.
  cli = procman({"--drones", "1-3", "status", "--wait", "1.5"});
  EXPECT_EQ(cli.exit_code, 1) << cli.output;
  EXPECT_TRUE(std::regex_search(cli.output, std::regex(R"(\ndrone2 +mapper +perception +STOPPED )"))) << cli.output;
  EXPECT_NE(cli.output.find("no deputy answered within 1.5 s on " + bus_url(kBasePort + 3)), std::string::npos)
      << cli.output;

  for (const char* bad : {"1-", "0-3", "3-1", "x", "1,,2"}) {
    cli = procman({"--drones", bad, "status"});
    EXPECT_EQ(cli.exit_code, 2) << bad << ": " << cli.output;
  }
  cli = procman({"--drone", "1", "--lcm-url", bus_url(7999), "status"});
  EXPECT_EQ(cli.exit_code, 2) << "one bus or the other: " << cli.output;
}

TEST(procman_deputy, SigtermStopsEveryCommandAndExits) {
  TempDir dir;
  const std::string url = bus_url(7944);
  const std::string config = dir.write("deputy.yaml", "deputy: term\nlog_dir: " + dir.path() +
                                                          "/logs\ncommands:\n" +
                                                          sleeper_command("a", "g") +
                                                          "    stop_signal: SIGTERM\n");
  StatusWatcher bus(url);
  Process deputy({DEPUTY_BIN, "--config", config, "--lcm-url", url}, dir.path() + "/deputy.out");
  const auto status = bus.wait_for(running("a"), kPatience);
  ASSERT_TRUE(status) << deputy.output();

  ASSERT_EQ(kill(deputy.pid(), SIGTERM), 0);
  EXPECT_EQ(deputy.wait(kPatience), 0) << deputy.output();
  const int group_a = find(*status, "a")->pid;
  EXPECT_TRUE(eventually([&] { return process_group_gone(group_a); }));
  EXPECT_NE(read_file(dir.path() + "/logs/a.log").find(" deputy killed by SIGTERM"), std::string::npos);
}

TEST(procman_deputy, MalformedOrdersAreCountedAndTheDeputyLivesOn) {
  TempDir dir;
  const std::string url = bus_url(7946);
  const std::string config = dir.write("deputy.yaml", "deputy: tough\nlog_dir: " + dir.path() +
                                                          "/logs\ncommands:\n" +
                                                          sleeper_command("a", "perception"));
  StatusWatcher bus(url);
  Process deputy({DEPUTY_BIN, "--config", config, "--lcm-url", url}, dir.path() + "/deputy.out");
  ASSERT_TRUE(bus.wait_for(running("a"), kPatience)) << deputy.output();

  procman_order_t order{};
  order.utime = 1;
  order.deputy = "tough";
  order.action = procman_order_t::ACTION_STOP;
  order.target = "a";
  std::vector<uint8_t> valid(order.getEncodedSize());
  order.encode(valid.data(), 0, int(valid.size()));
  // Every string length field set to what no string has (0 killed the deputy: issue 20), and
  // every truncation of the order.
  std::vector<std::vector<uint8_t>> malformed;
  const std::size_t deputy_length_at = 8 + 8;  // fingerprint, utime
  const std::size_t target_length_at = deputy_length_at + 4 + order.deputy.size() + 1 + 1;
  for (const std::size_t at : {deputy_length_at, target_length_at}) {
    for (const uint32_t bad : {0u, 0xffffffffu, 0x80000000u, 0x7fffffffu}) {
      std::vector<uint8_t> bytes = valid;
      for (int b = 0; b < 4; ++b) bytes[at + b] = uint8_t(bad >> (24 - 8 * b));
      malformed.push_back(bytes);
    }
  }
  for (std::size_t size = 1; size < valid.size(); ++size) {
    malformed.emplace_back(valid.begin(), valid.begin() + std::ptrdiff_t(size));
  }
  lcm::LCM sender(url);
  for (const auto& bytes : malformed) {
    sender.publish(mpcde::channels::kProcmanOrder, bytes.data(), unsigned(bytes.size()));
    std::this_thread::sleep_for(milliseconds(2));  // a burst on loopback multicast may drop
  }
  std::this_thread::sleep_for(milliseconds(200));
  EXPECT_FALSE(deputy.wait(milliseconds(0))) << deputy.output();
  ASSERT_TRUE(bus.wait_for(running("a"), kPatience)) << "still supervising: " << deputy.output();
  EXPECT_NE(deputy.output().find("(" + std::to_string(malformed.size()) + " rejected so far)"),
            std::string::npos)
      << deputy.output();
  EXPECT_TRUE(bus.wait_for([&](const procman_status_t& s) {
    return s.orders_rejected == int64_t(malformed.size());
  }, kPatience)) << "the count is in the status too";

  // The well-formed order still acts.
  sender.publish(mpcde::channels::kProcmanOrder, valid.data(), unsigned(valid.size()));
  EXPECT_TRUE(bus.wait_for(in_state("a", process_status_t::STATE_STOPPED), kPatience))
      << deputy.output();
  bus.send(procman_order_t::ACTION_EXIT, "");
  EXPECT_EQ(deputy.wait(kPatience), 0) << deputy.output();
}

TEST(procman_deputy, AnOrderSentAgainIsAppliedOnce) {
  // The CLI resends an order until it is answered; a restart sent five times restarts once.
  TempDir dir;
  const std::string url = bus_url(7947);
  const std::string config = dir.write("deputy.yaml", "deputy: once\nlog_dir: " + dir.path() +
                                                          "/logs\ncommands:\n" +
                                                          sleeper_command("a", "perception"));
  StatusWatcher bus(url);
  Process deputy({DEPUTY_BIN, "--config", config, "--lcm-url", url}, dir.path() + "/deputy.out");
  const auto first = bus.wait_for(running("a"), kPatience);
  ASSERT_TRUE(first) << deputy.output();
  const int pid = find(*first, "a")->pid;
  procman_order_t order{};
  order.utime = 42;
  order.deputy = "once";
  order.action = procman_order_t::ACTION_RESTART;
  order.target = "a";
  lcm::LCM sender(url);
  for (int i = 0; i < 5; ++i) {
    sender.publish(mpcde::channels::kProcmanOrder, &order);
    std::this_thread::sleep_for(milliseconds(100));
  }
  const auto restarted = bus.wait_for(running("a", pid), kPatience);
  ASSERT_TRUE(restarted) << deputy.output();
  const int new_pid = find(*restarted, "a")->pid;
  std::this_thread::sleep_for(milliseconds(1500));
  const auto later = bus.wait_for(running("a"), kPatience);
  ASSERT_TRUE(later);
  EXPECT_EQ(find(*later, "a")->pid, new_pid) << "restarted again by a copy of the order";
  EXPECT_EQ(later->order_utime, 42) << "its statuses carry the stamp of the order they answer";
  // A new order (another stamp) is applied.
  order.utime = 43;
  sender.publish(mpcde::channels::kProcmanOrder, &order);
  EXPECT_TRUE(bus.wait_for(running("a", new_pid), kPatience)) << deputy.output();
  bus.send(procman_order_t::ACTION_EXIT, "");
  EXPECT_EQ(deputy.wait(kPatience), 0) << deputy.output();
}

TEST(procman_deputy, TheCliTakesOnlyAStatusThatAnswersItsOrderByItsStamp) {
  // A stand-in deputy on the bus: it reports every 0.1 s but does not hear orders at first (as if
  // each were lost), then answers from the third copy on. A status that does not carry the
  // order's stamp is no answer, however new (a periodic status passed for one before).
  TempDir dir;
  const std::string url = bus_url(7948);
  lcm::LCM bus(url);
  struct Deaf {
    int copies = 0;
    int64_t answered = 0;
    void on_order(const lcm::ReceiveBuffer*, const std::string&, const procman_order_t* order) {
      if (++copies >= 3) answered = order->utime;
    }
  } deaf;
  bus.subscribe(mpcde::channels::kProcmanOrder, &Deaf::on_order, &deaf);
  const auto report_until = [&](Process& cli) {
    std::optional<int> exit_code;
    for (int i = 0; i < 40 && !exit_code; ++i) {
      procman_status_t status{};
      status.utime = mpcde::procman::wall_utime_now();
      status.deputy = "deaf";
      status.order_utime = deaf.answered;
      bus.publish(mpcde::channels::kProcmanStatus, &status);
      bus.handleTimeout(100);
      exit_code = cli.wait(milliseconds(0));
    }
    return exit_code;
  };
  deaf.copies = -1000;  // never answers
  Process unheard({PROCMAN_BIN, "--lcm-url", url, "stop", "all", "--deputy", "deaf", "--wait", "1"},
                  dir.path() + "/unheard.out");
  EXPECT_EQ(report_until(unheard), 1) << unheard.output();
  EXPECT_NE(unheard.output().find("deputy 'deaf' did not answer"), std::string::npos) << unheard.output();

  deaf.copies = 0;
  Process heard({PROCMAN_BIN, "--lcm-url", url, "stop", "all", "--deputy", "deaf", "--wait", "3"},
                dir.path() + "/heard.out");
  EXPECT_EQ(report_until(heard), 0) << heard.output();
  EXPECT_GE(deaf.copies, 3) << "sent again until answered";
}

TEST(procman_deputy, ACommandThatFallsSilentOnItsLivenessChannelIsRespawned) {
  // `sleep` stands for a hung module: alive while the test speaks for it on its channel, then
  // killed by the deputy 0.6 s after the last message, and respawned as after a crash.
  TempDir dir;
  const std::string url = bus_url(7949);
  const std::string config = dir.write(
      "deputy.yaml", "deputy: watchful\nlog_dir: " + dir.path() + "/logs\ncommands:\n" +
                         sleeper_command("a", "perception") +
                         "    respawn_backoff: {initial_s: 0.1}\n"
                         "    liveness: {channel: STATUS_A, timeout_s: 0.6}\n");
  StatusWatcher bus(url);
  Process deputy({DEPUTY_BIN, "--config", config, "--lcm-url", url}, dir.path() + "/deputy.out");
  const auto first = bus.wait_for(running("a"), kPatience);
  ASSERT_TRUE(first) << deputy.output();
  const int pid = find(*first, "a")->pid;
  lcm::LCM heart(url);
  const uint8_t beat[1] = {0};
  for (int i = 0; i < 15; ++i) {
    heart.publish("STATUS_A", beat, 1);
    std::this_thread::sleep_for(milliseconds(100));
  }
  // 1.5 s of messages, each within the 0.6 s: not killed (the log says so at once if it was).
  EXPECT_EQ(deputy.output().find("nothing on STATUS_A"), std::string::npos) << deputy.output();
  const auto respawned = bus.wait_for(
      [&](const procman_status_t& s) { return running("a", pid)(s) && find(s, "a")->restarts == 1; },
      kPatience);
  ASSERT_TRUE(respawned) << deputy.output();
  EXPECT_EQ(find(*respawned, "a")->exit_code, -SIGKILL);
  EXPECT_NE(deputy.output().find("nothing on STATUS_A for"), std::string::npos) << deputy.output();
  bus.send(procman_order_t::ACTION_EXIT, "");
  EXPECT_EQ(deputy.wait(kPatience), 0) << deputy.output();
}
