// Test kit (base/internal/): how the stability and accuracy tests report the
// numbers they measure — each as a gtest property (in the XML output) and
// all on one "[ numbers  ] label: key=value ..." line.
#ifndef RADIOPT_BASE_INTERNAL_TEST_NUMBERS_H_
#define RADIOPT_BASE_INTERNAL_TEST_NUMBERS_H_

#include <gtest/gtest.h>

#include <iostream>
#include <sstream>
#include <string>
#include <utility>

#include "radiopt/base/format.h"

namespace radiopt {
namespace testing_internal {

// Collects "key value" pairs, records each as a test property and prints
// them on one line when it goes out of scope.
class Numbers {
 public:
  explicit Numbers(std::string label) : label_(std::move(label)) {}
  ~Numbers() { std::cout << "[ numbers  ] " << label_ << ":" << line_.str() << "\n"; }
  void Add(const std::string& key, double value) {
    const std::string v = FormatNumber(value, 6);
    ::testing::Test::RecordProperty(key, v);
    line_ << " " << key << "=" << v;
  }

 private:
  std::string label_;
  std::ostringstream line_;
};

}  // namespace testing_internal
}  // namespace radiopt

#endif  // RADIOPT_BASE_INTERNAL_TEST_NUMBERS_H_
