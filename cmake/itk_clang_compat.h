// Included before every file of bcid_imaging when the compiler is clang (the sanitizer and
// fuzzing build). Debian's ITK 5.2 ships an itk_compiler_detection.h generated for GCC alone,
// which stops any other compiler with "Unsupported compiler". Clang 14 has every C++11/14
// feature that header probes, so it is defined here, as that header defines it for a compiler
// with them all, and the real header is skipped by its own include guard.
#pragma once

#if defined(__clang__) && !defined(ITK_COMPILER_DETECTION_H)
#define ITK_COMPILER_DETECTION_H
#define ITK_COMPILER_IS_GNU 0
#define ITK_COMPILER_IS_Clang 1
#define ITK_COMPILER_VERSION_MAJOR (__clang_major__)
#define ITK_COMPILER_VERSION_MINOR (__clang_minor__)
#define ITK_COMPILER_VERSION_PATCH (__clang_patchlevel__)
#define ITK_COMPILER_CXX_STATIC_ASSERT 1
#define ITK_ALIGNAS(X) alignas(X)
#define ITK_ALIGNOF(X) alignof(X)
#define ITK_DEPRECATED [[deprecated]]
#define ITK_DEPRECATED_MSG(MSG) [[deprecated(MSG)]]
#define ITK_CONSTEXPR constexpr
#define ITK_DELETED_FUNCTION = delete
#define ITK_EXTERN_TEMPLATE extern
#define ITK_FINAL final
#define ITK_NOEXCEPT noexcept
#define ITK_NOEXCEPT_EXPR(X) noexcept(X)
#define ITK_NULLPTR nullptr
#define ITK_OVERRIDE override
#define ITK_STATIC_ASSERT(X) static_assert(X, #X)
#define ITK_STATIC_ASSERT_MSG(X, MSG) static_assert(X, MSG)
#define ITK_THREAD_LOCAL thread_local
#endif
