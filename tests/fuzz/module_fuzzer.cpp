// libFuzzer harness of one module, built once per module (CMakeLists.txt gives the class, its
// header, its name and parameter overrides). Each input is a sequence of messages (records.hpp)
// on the channels the module subscribes to, fed through the module's own decode and handlers on
// an in-process bus, as the simulator hosts it. Besides the sanitizers' findings it aborts when
// - a message is neither accepted nor rejected (lost without a count), or
// - an output breaks its contract (output_contracts.hpp).
// `fuzz_MODULE --write-seeds DIR LOG...` writes its starting corpus (seed_corpus.hpp).
#include "mpcde/runtime/bus.hpp"
#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/config.hpp"
#include "mpcde/runtime/module.hpp"
#include "mpcde/runtime/params.hpp"
#include "output_contracts.hpp"
#include "records.hpp"
#include "seed_corpus.hpp"
#include MPCDE_FUZZ_MODULE_HEADER

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

namespace {

using Fuzzed = MPCDE_FUZZ_MODULE_CLASS;
const char* const kName = MPCDE_FUZZ_MODULE_NAME;

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "fuzz %s: %s\n", kName, what.c_str());
  std::abort();
}

// Its defaults with the harness's overrides, read once.
const Fuzzed::Params& fuzz_params() {
  static const Fuzzed::Params params = [] {
    Fuzzed::Params p;
    mpcde::ParamSet set(kName);
    p.declare(set);
    set.load(mpcde::ConfigNode::load_string(MPCDE_FUZZ_MODULE_PARAMS, "fuzz parameters"));
    return p;
  }();
  return params;
}

std::unique_ptr<Fuzzed> make_module(mpcde::Bus& bus) {
  return std::make_unique<Fuzzed>(mpcde::ModuleContext{bus, 1, 0}, fuzz_params());
}

// Every message on the bus that the module published must keep its type's contract.
struct OutputWatch {
  void on_message(const lcm::ReceiveBuffer* buffer, const std::string& channel) {
    const mpcde::channels::ChannelSpec* spec = mpcde::channels::find(channel);
    if (!spec) return;  // an input channel's name the fuzzer made up is not on the registry
    const std::string why = mpcde::fuzz::broken_output(spec->type, buffer->data, int(buffer->data_size));
    if (!why.empty()) fail("published on " + channel + " " + why);
  }
};

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  spdlog::set_level(spdlog::level::off);  // rejections are counted; printing them is slow
  if (const auto request = mpcde::fuzz::seed_request(*argc, *argv)) {
    mpcde::Bus bus("memq://");
    mpcde::fuzz::write_module_seeds(make_module(bus)->input_channels(), *request);
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  mpcde::Bus bus("memq://");
  std::unique_ptr<Fuzzed> module = make_module(bus);
  const std::vector<std::string> inputs = module->input_channels();
  OutputWatch watch;
  for (const mpcde::channels::ChannelSpec& spec : mpcde::channels::registry()) {
    const bool input = std::find(inputs.begin(), inputs.end(), spec.name) != inputs.end();
    if (!input) bus.lcm().subscribe(spec.name, &OutputWatch::on_message, &watch);
  }
  int64_t fed = 0;
  for (const mpcde::fuzz::Record& r : mpcde::fuzz::split_records(data, size, inputs.size())) {
    bus.lcm().publish(inputs[r.channel], r.data, unsigned(r.size));
    bus.drain();
    ++fed;
    const mpcde::module_status_t& s = module->status();
    if (s.messages_received + s.messages_rejected != fed) {
      fail(std::to_string(fed) + " messages fed, " + std::to_string(s.messages_received) +
           " accepted and " + std::to_string(s.messages_rejected) + " rejected");
    }
    if (module->clock_reset_requested()) {  // as module_main and the simulator do
      module.reset();
      module = make_module(bus);
      fed = 0;
    }
  }
  return 0;
}
