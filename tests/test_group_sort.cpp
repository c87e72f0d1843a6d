// The in-kernel group sort (kernels/kdem/group_sort.hpp) against std::sort: groups on both sides of
// the insertion-sort limit, in random, reversed and sorted order, by value and by key, one kernel
// thread per group as the cell list and the field bins use it.
#include <algorithm>
#include <catch2/catch.hpp>
#include <numeric>
#include <random>
#include <vector>

#include "kdem/group_sort.hpp"

using namespace kdem;

namespace {

enum class Start { shuffled, reversed, sorted };

// Sorts every group of `entries` (groups given by `offsets`) on the device and returns the result.
template <class Less>
std::vector<int> sort_groups_on_device(const std::vector<int>& entries, const std::vector<int>& offsets,
                                       const Less& less) {
  IntView v("entries", entries.size());
  IntView off("offsets", offsets.size());
  auto hv = Kokkos::create_mirror_view(v);
  auto ho = Kokkos::create_mirror_view(off);
  for (size_t k = 0; k < entries.size(); ++k) hv(k) = entries[k];
  for (size_t k = 0; k < offsets.size(); ++k) ho(k) = offsets[k];
  Kokkos::deep_copy(v, hv);
  Kokkos::deep_copy(off, ho);
  Kokkos::parallel_for(
      "test::sort_groups", Kokkos::RangePolicy<ExecSpace>(0, static_cast<int>(offsets.size()) - 1),
      KOKKOS_LAMBDA(int g) { sort_group(v, off(g), off(g + 1), less); });
  Kokkos::deep_copy(hv, v);
  return std::vector<int>(hv.data(), hv.data() + entries.size());
}

}  // namespace

TEST_CASE("group sort orders every group as std::sort, short and long, by value and by key") {
  const Start start = GENERATE(Start::shuffled, Start::reversed, Start::sorted);
  const std::vector<int> sizes = {0, 1, 2, 7, kInsertionSortMax, kInsertionSortMax + 1, 100, 2049};
  std::mt19937 gen(12345);
  std::vector<int> entries, offsets = {0};
  const int total = std::accumulate(sizes.begin(), sizes.end(), 0);
  std::vector<int> values(total);
  std::iota(values.begin(), values.end(), 0);
  std::shuffle(values.begin(), values.end(), gen);  // distinct entries, as particle indices are
  for (int size : sizes) {
    std::vector<int> group(values.begin() + offsets.back(), values.begin() + offsets.back() + size);
    if (start != Start::shuffled) std::sort(group.begin(), group.end());
    if (start == Start::reversed) std::reverse(group.begin(), group.end());
    entries.insert(entries.end(), group.begin(), group.end());
    offsets.push_back(offsets.back() + size);
  }

  SECTION("by value") {
    std::vector<int> expect = entries;
    for (size_t g = 0; g + 1 < offsets.size(); ++g)
      std::sort(expect.begin() + offsets[g], expect.begin() + offsets[g + 1]);
    CHECK(sort_groups_on_device(entries, offsets, ByValue{}) == expect);
  }
  SECTION("by key (a permutation, as particle ids are)") {
    std::vector<int> keys(total);
    std::iota(keys.begin(), keys.end(), 1000);
    std::shuffle(keys.begin(), keys.end(), gen);
    IntView key("keys", total);
    auto hk = Kokkos::create_mirror_view(key);
    for (int k = 0; k < total; ++k) hk(k) = keys[k];
    Kokkos::deep_copy(key, hk);
    std::vector<int> expect = entries;
    for (size_t g = 0; g + 1 < offsets.size(); ++g)
      std::sort(expect.begin() + offsets[g], expect.begin() + offsets[g + 1],
                [&](int a, int b) { return keys[a] < keys[b]; });
    CHECK(sort_groups_on_device(entries, offsets, ByKey{key}) == expect);
  }
}
