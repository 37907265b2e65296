// Fixture for scripts/tests/check_sizes_test.py: every function here, with the name and the
// first line and length that check-sizes.py must report (the expectations sit in the test).
#include <string>
#define BRACES { }
#define LONG_MACRO(x) \
  int x() {           \
    return 1;         \
  }

namespace fixture {
namespace {

// A one-line signature: "a { in a comment" and '}' literals must not count.
int oneLine(int a) {
  const char* s = "{ not a brace }";
  char c = '}';
  /* { nor these } */
  return a + s[0] + c;
}

// The signature spans three lines and its brace has a line of its own.
std::string
multiLine(const std::string& a,
          int b)
{
  return a + std::to_string(b);
}

const auto kLambda = [](int x) {
  return x;  // a lambda at namespace level is an initialisation, not a function
};

}  // namespace

template <typename T,
          int N = 3>
T templated(T value, int scale = 2) {
  auto twice = [&](T v) {
    return v * scale;
  };
  return twice(value) + N;
}

struct Widget {
  Widget(int a, int b)
      : a_(a),
        b_{b} {
    a_ += b_;
  }
  int operator()(int x) const { return x + a_; }
  bool operator==(const Widget& o) const noexcept {
    return a_ == o.a_;
  }

 private:
  int a_ = 0;
  int b_{0};
};

auto trailing(int a) -> int {
  if (a > 0) {
    return R"(raw { string ) with "quotes" )";
  }
  return 0;
}

}  // namespace fixture
