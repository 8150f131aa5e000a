#pragma once

#include <compare>

namespace tandem {

/// An index that knows what it indexes: a LinkIndex cannot be passed where a DofIndex is
/// expected. `-1` (the default) means none.
template <class Tag>
struct TypedIndex {
  int value = -1;

  constexpr TypedIndex() = default;
  constexpr explicit TypedIndex(int index) : value(index) {}
  constexpr bool valid() const { return value >= 0; }
  constexpr auto operator<=>(const TypedIndex&) const = default;
};

/// Index of a link in a robot model (0 is the root link).
using LinkIndex = TypedIndex<struct LinkIndexTag>;
/// Index of a degree of freedom (the k-th movable joint) in a robot model.
using DofIndex = TypedIndex<struct DofIndexTag>;

}  // namespace tandem
