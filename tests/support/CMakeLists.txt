# Test support: a global allocation counter. Link it into any test binary that proves a code
# path is heap-free; it replaces operator new/delete (and malloc on glibc) for that binary.
add_library(pampc_alloc_counter STATIC allocation_counter.cpp)
target_include_directories(pampc_alloc_counter PUBLIC ${PROJECT_SOURCE_DIR})
