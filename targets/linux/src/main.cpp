// btdmp-controller --can IFACE --model MODEL.json [options]: docs/can.md, "The Linux controller".
#include "btdmp/linux/daemon.hpp"
#include "btdmp/linux/json_model.hpp"

int main(int argc, char** argv) {
  btdmp::linux_target::JsonModel model;
  return btdmp::linux_target::controller_main(argc, argv, model);
}
