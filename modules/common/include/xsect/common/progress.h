#pragma once
/// xsect::common progress: stages report through a value passed in, never a global
/// (STYLE.md §12). The CLI renders it on stderr ("[diagram] 42%"); --quiet passes none.
#include <functional>
#include <string_view>

namespace xsect {

struct Progress {
  std::function<void(std::string_view stage, double fraction)> on_step;
  void operator()(std::string_view stage, double fraction) const {
    if (on_step) on_step(stage, fraction);
  }
};

}  // namespace xsect
