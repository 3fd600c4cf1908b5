// The key filter between GLFW and Dear ImGui 1.86 (ui/key_taps.h): a frame
// sees every key that went down since the last one, with the modifiers that
// were down with it.
#include <gtest/gtest.h>

#include <map>
#include <vector>

#include "ui/key_taps.h"

namespace rodcarry::ui {
namespace {

constexpr int kCtrl = 341, kQ = 81;  // GLFW_KEY_LEFT_CONTROL, GLFW_KEY_Q

// What ImGui 1.86 keeps: each key's up/down state, set by the events passed on.
struct Keys {
  std::map<int, bool> down;
  KeyTaps taps{[this](const KeyTaps::Event& e) { down[e.key] = e.action == KeyTaps::kPress; }};
  void press(int key) { taps.feed({key, 0, KeyTaps::kPress, 0}); }
  void release(int key) { taps.feed({key, 0, KeyTaps::kRelease, 0}); }
  // A frame: what it sees down, then the filter's after-frame step.
  std::map<int, bool> frame() {
    const auto seen = down;
    taps.after_frame();
    return seen;
  }
};

TEST(KeyTaps, CtrlQAsXdotoolSendsItIsSeenWholeWhenItsEventsSpanTwoPolls) {
  // xdotool's order: Ctrl down, Q down, Ctrl up, Q up. Ctrl in one poll, the
  // rest in the next: the second frame sees Q down with Ctrl still down.
  Keys k;
  k.press(kCtrl);
  auto f1 = k.frame();
  EXPECT_TRUE(f1[kCtrl]);
  k.press(kQ);
  k.release(kCtrl);
  k.release(kQ);
  auto f2 = k.frame();
  EXPECT_TRUE(f2[kQ]);
  EXPECT_TRUE(f2[kCtrl]);
  auto f3 = k.frame();  // the held releases have gone through
  EXPECT_FALSE(f3[kQ]);
  EXPECT_FALSE(f3[kCtrl]);
}

TEST(KeyTaps, TapsWithinOnePollAreEachSeenDownForAFrameInOrder) {
  Keys k;
  k.press(kQ);
  k.release(kQ);
  k.press(kQ);
  k.release(kQ);
  EXPECT_TRUE(k.frame()[kQ]);   // the first tap
  EXPECT_TRUE(k.frame()[kQ]);   // the second, held behind the first's release
  EXPECT_FALSE(k.frame()[kQ]);  // and up after it
  // A release with nothing pressed since the last frame goes through at once.
  k.press(kCtrl);
  k.frame();
  k.release(kCtrl);
  EXPECT_FALSE(k.down[kCtrl]);
}

}  // namespace
}  // namespace rodcarry::ui
