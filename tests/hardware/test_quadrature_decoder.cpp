// QuadratureDecoder: 4x decoding of A/B edges, direction, bounce and illegal transitions.
#include <catch2/catch.hpp>

#include "pipescan/hardware/quadrature_decoder.h"

using pipescan::hardware::QuadratureDecoder;

namespace {

// Forward (A leads B): which line changes at each step from phase p to p + 1, and to what.
struct Step {
  bool lineB;
  bool level;
};
constexpr Step kForward[4] = {{false, true}, {true, true}, {false, false}, {true, false}};
constexpr Step kBackward[4] = {{true, true}, {false, true}, {true, false}, {false, false}};

}  // namespace

TEST_CASE("quadrature decoder counts every edge forward and backward") {
  QuadratureDecoder decoder;
  decoder.reset(false, false);
  for (int i = 0; i < 400; ++i) decoder.edge(kForward[i % 4].lineB, kForward[i % 4].level);
  CHECK(decoder.counts() == 400);  // 100 cycles, 4 counts each
  CHECK(decoder.direction() == 1);
  for (int i = 0; i < 150; ++i) decoder.edge(kBackward[i % 4].lineB, kBackward[i % 4].level);
  CHECK(decoder.counts() == 250);
  CHECK(decoder.direction() == -1);
  CHECK(decoder.illegalTransitions() == 0);
  CHECK(decoder.edges() == 550);
}

TEST_CASE("quadrature decoder reverse flag counts the other way") {
  QuadratureDecoder decoder(true);
  decoder.reset(false, false);
  for (int i = 0; i < 8; ++i) decoder.edge(kForward[i % 4].lineB, kForward[i % 4].level);
  CHECK(decoder.counts() == -8);
}

TEST_CASE("quadrature decoder starts from the levels read at request time") {
  QuadratureDecoder decoder;
  decoder.reset(true, true);  // phase 2 (11): the next forward edge is A falling
  decoder.edge(false, false);
  decoder.edge(true, false);
  CHECK(decoder.counts() == 2);
  CHECK(decoder.illegalTransitions() == 0);
}

TEST_CASE("quadrature decoder: a bouncing line cancels out") {
  QuadratureDecoder decoder;
  decoder.reset(false, false);
  decoder.edge(false, true);  // A rises: +1
  for (int bounce = 0; bounce < 5; ++bounce) {
    decoder.edge(false, false);  // back
    decoder.edge(false, true);   // forward again
  }
  CHECK(decoder.counts() == 1);
  CHECK(decoder.illegalTransitions() == 0);
}

TEST_CASE("quadrature decoder counts illegal transitions and keeps its count") {
  QuadratureDecoder decoder;
  decoder.reset(false, false);
  decoder.edge(false, true);  // +1 (10)
  decoder.edge(false, true);  // A rises again: its falling edge was missed
  CHECK(decoder.illegalTransitions() == 1);
  CHECK(decoder.counts() == 1);
  decoder.levels(false, true);  // 10 -> 01: both lines changed at once
  CHECK(decoder.illegalTransitions() == 2);
  CHECK(decoder.counts() == 1);
  // It resynchronised on 01: the next forward step is B falling (01 -> 00).
  decoder.edge(true, false);
  CHECK(decoder.counts() == 2);
  decoder.levels(false, false);  // unchanged sample: no edge
  CHECK(decoder.edges() == 4);
}
