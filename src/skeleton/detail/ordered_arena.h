#pragma once
// An allocator whose addresses grow in allocation order, for CGAL's MCF skeletonizer.
//
// Why: CGAL's Mean_curvature_flow_skeletonization collapses short edges in the order of a
// std::set<edge_descriptor>; its internal mesh is a Polyhedron_3 whose edge descriptors
// compare by *address*. With malloc, addresses depend on the heap's history (what the
// program allocated and freed before, even a progress callback's strings), so the same mesh
// gave different skeletons in different programs (PITFALLS.md: elephant 290–312 nodes). With
// this allocator the polyhedron's elements live in one reserved region, handed out in
// allocation order with deterministic (LIFO, per size) reuse, so address order — and the
// skeleton — depends only on the input.
//
// Only `CGAL_ALLOCATOR(int)` (the Polyhedron/HalfedgeDS default) is redirected; every other
// CGAL_ALLOCATOR(T) stays std::allocator<T>, so no type shared with other translation units
// changes (no ODR violation). Include this header before any CGAL header, in one .cpp only.

#include <sys/mman.h>

#include <cstddef>
#include <new>
#include <type_traits>
#include <unordered_map>
#include <vector>

namespace skelsym::detail {

/// Thrown when the reserved region is used up; the caller retries with a larger one.
struct ArenaExhausted : std::bad_alloc {
  [[nodiscard]] const char* what() const noexcept override { return "ordered arena exhausted"; }
};

class OrderedArena {
 public:
  /// Reserves `capacity` bytes of address space; pages are committed only when touched.
  explicit OrderedArena(std::size_t capacity) : capacity_(capacity) {
    void* p = mmap(nullptr, capacity_, PROT_READ | PROT_WRITE,
                   MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    base_ = static_cast<char*>(p);
  }
  ~OrderedArena() { munmap(base_, capacity_); }
  OrderedArena(const OrderedArena&) = delete;
  OrderedArena& operator=(const OrderedArena&) = delete;

  void* allocate(std::size_t bytes) {
    bytes = round(bytes);
    auto it = free_.find(bytes);
    if (it != free_.end() && !it->second.empty()) {
      void* p = it->second.back();
      it->second.pop_back();
      return p;
    }
    if (used_ + bytes > capacity_) throw ArenaExhausted();
    void* p = base_ + used_;
    used_ += bytes;
    return p;
  }
  void deallocate(void* p, std::size_t bytes) { free_[round(bytes)].push_back(p); }
  [[nodiscard]] bool owns(const void* p) const {
    const char* c = static_cast<const char*>(p);
    return c >= base_ && c < base_ + capacity_;
  }
  [[nodiscard]] std::size_t used() const { return used_; }

  /// The arena that ArenaAllocator uses on this thread, or nullptr (then: operator new).
  static OrderedArena*& current() {
    thread_local OrderedArena* arena = nullptr;
    return arena;
  }

 private:
  static std::size_t round(std::size_t b) { return (b + 15) & ~static_cast<std::size_t>(15); }
  char* base_ = nullptr;
  std::size_t capacity_ = 0;
  std::size_t used_ = 0;
  std::unordered_map<std::size_t, std::vector<void*>> free_;  // keyed by size, never by address
};

/// Makes `arena` current on this thread for the scope's lifetime.
class ArenaScope {
 public:
  explicit ArenaScope(OrderedArena& arena) : previous_(OrderedArena::current()) {
    OrderedArena::current() = &arena;
  }
  ~ArenaScope() { OrderedArena::current() = previous_; }
  ArenaScope(const ArenaScope&) = delete;
  ArenaScope& operator=(const ArenaScope&) = delete;

 private:
  OrderedArena* previous_;
};

template <class T>
struct ArenaAllocator {
  using value_type = T;
  template <class U>
  struct rebind {
    using other = ArenaAllocator<U>;
  };
  ArenaAllocator() noexcept = default;
  template <class U>
  ArenaAllocator(const ArenaAllocator<U>&) noexcept {}

  T* allocate(std::size_t n) {
    if (OrderedArena* a = OrderedArena::current()) return static_cast<T*>(a->allocate(n * sizeof(T)));
    return static_cast<T*>(::operator new(n * sizeof(T)));
  }
  void deallocate(T* p, std::size_t n) noexcept {
    OrderedArena* a = OrderedArena::current();
    if (a != nullptr && a->owns(p))
      a->deallocate(p, n * sizeof(T));
    else
      ::operator delete(p);
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
  template <class U>
  void destroy(U* p) {
    p->~U();
  }
  friend bool operator==(const ArenaAllocator&, const ArenaAllocator&) noexcept { return true; }
  friend bool operator!=(const ArenaAllocator&, const ArenaAllocator&) noexcept { return false; }
};

/// What CGAL_ALLOCATOR(T) means in the including TU: the arena for `int` (the HalfedgeDS
/// default argument, rebound to vertices, halfedges and faces), std::allocator otherwise.
template <class T>
using CgalAllocatorFor = std::conditional_t<std::is_same_v<T, int>, ArenaAllocator<int>, std::allocator<T>>;

}  // namespace skelsym::detail

#define CGAL_ALLOCATOR(T) ::skelsym::detail::CgalAllocatorFor<T>
