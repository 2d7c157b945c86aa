// The one spawner: where a child's output goes, its process group, its environment, and a
// program that cannot be started.
#include "mpcde/procman/child_process.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

using namespace mpcde::procman;

namespace {

std::string read_all(int fd) {
  std::string text;
  char buffer[256];
  for (;;) {
    const ssize_t n = read(fd, buffer, sizeof buffer);
    if (n > 0) text.append(buffer, std::size_t(n));
    else if (n == 0) return text;
    else if (errno != EAGAIN && errno != EINTR) return text;
    else usleep(1000);
  }
}

int exit_code(pid_t pid) {
  int status = 0;
  EXPECT_TRUE(wait_for(pid, std::chrono::seconds(10), &status));
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST(SpawnChild, PipesCarryStdoutAndStderrApartAndTheEnvironmentIsTheWholeOfIt) {
  ChildSpec spec;
  spec.argv = {"sh", "-c", "echo out $MPCDE_PROBE $HOME; echo err >&2; read line || echo no-stdin"};
  spec.environment = {"MPCDE_PROBE=42", "PATH=/usr/bin:/bin"};
  SpawnedChild child = spawn_child(spec);
  EXPECT_EQ(read_all(child.stdout_fd.get()), "out 42\nno-stdin\n");  // no HOME: not inherited
  EXPECT_EQ(read_all(child.stderr_fd.get()), "err\n");
  EXPECT_EQ(exit_code(child.pid), 0);
}

TEST(SpawnChild, AFileTakesBothStreamsAndNoPipesAreMade) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("mpcde_spawn_" + std::to_string(getpid()) + ".log");
  ChildSpec spec;
  spec.argv = {"sh", "-c", "echo out; echo err >&2"};
  spec.environment = environment_with();
  spec.output = ChildSpec::Output::kFile;
  spec.output_path = path.string();
  SpawnedChild child = spawn_child(spec);
  EXPECT_LT(child.stdout_fd.get(), 0);
  EXPECT_LT(child.stderr_fd.get(), 0);
  EXPECT_EQ(exit_code(child.pid), 0);
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "out\nerr\n");
  std::filesystem::remove(path);
}

TEST(SpawnChild, AGroupOfItsOwnOrTheParents) {
  for (const bool own : {true, false}) {
    ChildSpec spec;
    spec.argv = {"sleep", "5"};
    spec.environment = environment_with();
    spec.own_process_group = own;
    spec.output = ChildSpec::Output::kInherit;
    const pid_t pid = spawn_child(spec).pid;
    EXPECT_EQ(getpgid(pid), own ? pid : getpgrp()) << "own group: " << own;
    stop(pid, SIGTERM);
    EXPECT_FALSE(wait_for(pid, std::chrono::milliseconds(0)));  // reaped by stop()
  }
}

TEST(SpawnChild, AProgramThatCannotBeStartedIsAnErrorWithTheReason) {
  ChildSpec spec;
  spec.argv = {"/nonexistent/mpcde-no-such-program"};
  try {
    spawn_child(spec);
    FAIL() << "no error";
  } catch (const SpawnError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot execute '/nonexistent/mpcde-no-such-program'"),
              std::string::npos) << e.what();
  }
  EXPECT_THROW(spawn_child(ChildSpec{}), SpawnError);  // no program at all
}

TEST(EnvironmentWith, OverridesReplaceInheritedValues) {
  setenv("MPCDE_SPAWN_TEST", "old", 1);
  const auto env = environment_with({{"MPCDE_SPAWN_TEST", "new"}});
  EXPECT_EQ(std::count(env.begin(), env.end(), "MPCDE_SPAWN_TEST=new"), 1);
  EXPECT_EQ(std::count(env.begin(), env.end(), "MPCDE_SPAWN_TEST=old"), 0);
}
