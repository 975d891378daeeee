// GoogleTest with a QApplication for the widgets, sockets and timers under test. Listing the
// tests (done at build time, with no display) needs no QApplication, so none is made then.
#include <QApplication>

#include <gtest/gtest.h>

#include <memory>

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  std::unique_ptr<QApplication> app;
  if (!testing::GTEST_FLAG(list_tests)) app = std::make_unique<QApplication>(argc, argv);
  return RUN_ALL_TESTS();
}
