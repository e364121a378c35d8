// Writes the model the codegen tests compile (btdmp_add_model) and replay: the learner run on one
// synthetic demonstration (3-D position + orientation, a "holding" condition that splits it into
// two trajectories), with a small grid and a tight epsilon so that the action is a chain of
// several DMPs. Deterministic: the same learner gives the same bytes.
#include <exception>
#include <iostream>

#include "btdmp/extras/synthetic.hpp"
#include "btdmp/learn/learn.hpp"
#include "btdmp/learn/model_bt.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_test_model OUT.json\n";
    return 2;
  }
  try {
    using namespace btdmp::learn;
    SyntheticOptions s;
    s.duration = 4.0;
    s.via_points = 4;
    Demo demo = make_synthetic_demo(7, s);
    demo.source = "synthetic7.csv";
    LearnOptions o;
    o.grid.basis = {10, 20};
    o.grid.alpha = {2, 4, 8};
    o.grid.threads = 1;
    o.segment.epsilon = 0.0005;
    o.segment.noise_factor =
        0;                     // the bare epsilon (issue 14's noise-aware default would not split)
    o.smooth.enabled = false;  // the synthetic noise is what the tight epsilon splits on
    LearnedModel m = learn_model({demo}, o);
    learn_model_bt(m);
    save_model(m, argv[1]);
  } catch (const std::exception& e) {
    std::cerr << "make_test_model: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
