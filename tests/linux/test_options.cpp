// btdmp-controller's arguments and model loading: each refusal is one line naming the problem.
#include <catch2/catch.hpp>
#include <cerrno>
#include <string>
#include <vector>

#include "btdmp/linux/daemon.hpp"
#include "btdmp/linux/json_model.hpp"
#include "btdmp/linux/options.hpp"

namespace lt = btdmp::linux_target;
namespace can = btdmp::rt::can;

namespace {

lt::ParseResult parse(std::vector<const char*> args, bool builtin = false) {
  args.insert(args.begin(), "btdmp-controller");
  return lt::parse_options(static_cast<int>(args.size()), args.data(), builtin);
}

}  // namespace

TEST_CASE("the defaults: FD at 1 kHz, SYNC pacing, nodes 1 and 2", "[linux]") {
  const lt::ParseResult r = parse({"--can", "vcan0", "--model", "m.json"});
  REQUIRE(r.ok());
  const lt::Options& o = r.options;
  CHECK(o.interface == "vcan0");
  CHECK(o.model == "m.json");
  CHECK(o.bus == can::Bus::Fd);
  CHECK(o.pacing == can::Pacing::Sync);
  CHECK(lt::period_us(o) == 1000);
  const can::NodeConfig nc = lt::node_config(o);
  CHECK(nc.link.controller == 1);
  CHECK(nc.link.arm == 2);
  CHECK(nc.status_every == 10);
  CHECK(nc.sync_timeout_us == 50'000);
  const btdmp::rt::Config c = lt::controller_config(o);
  CHECK(c.period_us == 1000);
  CHECK(c.watchdog_us == 10'000);  // ten periods
  CHECK(c.end_hold_us == 100'000);
  CHECK(o.sched_fifo == 0);
  CHECK_FALSE(o.mlock);
}

TEST_CASE("every option is read, in both spellings", "[linux]") {
  const lt::ParseResult r = parse({"--can=can1",
                                   "--model",
                                   "m.json",
                                   "--bus",
                                   "classic",
                                   "--node",
                                   "5",
                                   "--arm-node=9",
                                   "--pace",
                                   "free",
                                   "--watchdog-us",
                                   "8000",
                                   "--sched-fifo",
                                   "80",
                                   "--mlock",
                                   "--status-every",
                                   "20",
                                   "--end-hold-us",
                                   "0",
                                   "--sync-timeout-us",
                                   "0"});
  REQUIRE(r.ok());
  const lt::Options& o = r.options;
  CHECK(o.interface == "can1");
  CHECK(o.bus == can::Bus::Classic);
  CHECK(lt::period_us(o) == 2000);  // classic: 500 Hz
  CHECK(o.node == 5);
  CHECK(o.arm_node == 9);
  CHECK(o.pacing == can::Pacing::FreeRunning);
  CHECK(lt::controller_config(o).watchdog_us == 8000);
  // Classic without --watchdog-us: ten periods of 2 ms.
  CHECK(lt::controller_config(parse({"--can", "c", "--model", "m", "--bus", "classic"}).options)
            .watchdog_us == 20'000);
  CHECK(o.sched_fifo == 80);
  CHECK(o.mlock);
  CHECK(lt::node_config(o).status_every == 20);
  CHECK(lt::controller_config(o).end_hold_us == 0);
  CHECK(lt::node_config(o).sync_timeout_us == 0);
  CHECK(lt::period_us(parse({"--can", "c", "--model", "m", "--period-us", "4000"}).options) ==
        4000);
}

TEST_CASE("bad arguments are refused with the problem named", "[linux]") {
  using Case = std::pair<std::vector<const char*>, std::string>;
  const std::vector<Case> cases = {
      {{"--can", "vcan0"}, "--model MODEL.json is required"},
      {{"--can", "vcan0", "--model", "m", "--bus", "xl"}, "unknown --bus 'xl' (fd, classic)"},
      {{"--can", "vcan0", "--model", "m", "--pace", "fast"}, "unknown --pace 'fast' (sync, free)"},
      {{"--can", "vcan0", "--model", "m", "--node", "0"},
       "bad --node '0': expected a whole number 1..63"},
      {{"--can", "vcan0", "--model", "m", "--arm-node", "64"},
       "bad --arm-node '64': expected a whole number 1..63"},
      {{"--can", "vcan0", "--model", "m", "--node", "2"},
       "--node and --arm-node are both 2: they must differ"},
      {{"--can", "vcan0", "--model", "m", "--period-us", "12x"},
       "bad --period-us '12x': expected a whole number 1..1000000"},
      {{"--can", "vcan0", "--model", "m", "--period-us", "-5"},
       "bad --period-us '-5': expected a whole number 1..1000000"},
      {{"--can", "vcan0", "--model", "m", "--sched-fifo", "100"},
       "bad --sched-fifo '100': expected a whole number 1..99"},
      {{"--can", "vcan0", "--model", "m", "--status-every", "0"},
       "bad --status-every '0': expected a whole number 1..65535"},
      {{"--can", "vcan0", "--model", "m", "--fast"}, "unknown option '--fast'"},
      {{"--can", "vcan0", "--model", "m", "extra"}, "unexpected argument 'extra'"},
      {{"--can", "vcan0", "--model"}, "--model needs a value"},
      {{"--can="}, "--can needs an interface name"},
  };
  for (const Case& c : cases) {
    const lt::ParseResult r = parse(c.first);
    INFO(c.second);
    CHECK(r.error == c.second);
  }
}

TEST_CASE("a missing --can is reported after the model is loaded", "[linux]") {
  const lt::ParseResult r = parse({"--model", "m.json"});
  CHECK(r.ok());
  CHECK(lt::require_interface(r.options) == "--can IFACE is required (e.g. --can can0)");
  CHECK(lt::require_interface(parse({"--can", "vcan0", "--model", "m"}).options).empty());
}

TEST_CASE("a controller with a built-in model refuses --model and needs none", "[linux]") {
  CHECK(parse({"--can", "vcan0"}, true).ok());
  CHECK(parse({"--can", "vcan0", "--model", "m.json"}, true).error ==
        "--model: this controller has its model built in (btdmp_add_controller)");
  CHECK(lt::usage("x", true).find("--model") == std::string::npos);
  CHECK(lt::usage("x", false).find("--model MODEL.json") != std::string::npos);
}

TEST_CASE("--help is honoured before any check", "[linux]") {
  const lt::ParseResult r = parse({"--help"});
  CHECK(r.ok());
  CHECK(r.options.help);
}

TEST_CASE("real-time refusals say what was asked and what grants it", "[linux]") {
  const std::string s = lt::sched_fifo_error(80, EPERM);
  CHECK(s.find("--sched-fifo 80: sched_setscheduler(SCHED_FIFO) failed: Operation not permitted") ==
        0);
  CHECK(s.find("CAP_SYS_NICE") != std::string::npos);
  const std::string m = lt::mlock_error(ENOMEM);
  CHECK(m.find("--mlock: mlockall(MCL_CURRENT | MCL_FUTURE) failed: Cannot allocate memory") == 0);
  CHECK(m.find("RLIMIT_MEMLOCK") != std::string::npos);
}

#ifdef BTDMP_LINUX_REACH_MODEL
TEST_CASE("the JSON model loads through the host path and inits the runtime", "[linux]") {
  lt::Options o;
  o.model = BTDMP_LINUX_REACH_MODEL;
  lt::JsonModel m;
  REQUIRE(m.init(o, lt::controller_config(o)) == "");
  CHECK(m.core().model != nullptr);
  CHECK(m.core().pos_dims == 2);  // the reach model: 2-D position, no orientation
  CHECK(m.core().config.period_us == 1000);
  can::ControllerNode node;
  CHECK(can::node_init(node, m.core(), lt::node_config(o)) == can::NodeError::Ok);
}

TEST_CASE("a missing or broken model is one line naming the file", "[linux]") {
  lt::Options o;
  o.model = "missing.json";
  lt::JsonModel m;
  CHECK(m.init(o, lt::controller_config(o)) == "model missing.json: cannot open file");
  o.model = BTDMP_LINUX_REACH_MODEL;
  btdmp::rt::Config bad = lt::controller_config(o);
  bad.period_us = 0;
  CHECK(m.init(o, bad) == "model '" + o.model + "': the runtime rejects the configuration: " +
                              btdmp::rt::to_string(btdmp::rt::InitError::BadConfig));
}

TEST_CASE("controller_main exits 2 on a missing model, before touching the bus", "[linux]") {
  lt::JsonModel m;
  const char* argv[] = {"btdmp-controller", "--can", "vcan0", "--model", "missing.json"};
  CHECK(lt::controller_main(5, argv, m) == lt::kExitUsage);
  const char* bus[] = {"btdmp-controller", "--can", "vcan0", "--model", "m", "--bus", "xl"};
  CHECK(lt::controller_main(7, bus, m) == lt::kExitUsage);
  const char* no_can[] = {"btdmp-controller", "--model", "missing.json"};
  CHECK(lt::controller_main(3, no_can, m) == lt::kExitUsage);
}
#endif
