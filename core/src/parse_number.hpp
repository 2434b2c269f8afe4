// std::from_chars for double where the standard library has it (libstdc++ 11+), else the
// same grammar by hand for libc++ before 17 (the WebAssembly build): the longest prefix of
// the form digits[.digits][(e|E)[+|-]digits] (or .digits…), converted by strtod, which is
// correctly rounded. No sign, no hex, no inf/nan: the callers reject those first.
#pragma once

#include <cerrno>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>
#include <system_error>

namespace dyad::detail {

inline std::from_chars_result parseDouble(const char* first, const char* last, double& value)
{
#if defined(__cpp_lib_to_chars)
    return std::from_chars(first, last, value);
#else
    const auto digits = [last](const char* p) {
        while (p != last && std::isdigit(static_cast<unsigned char>(*p))) ++p;
        return p;
    };
    const char* p = digits(first);
    bool any = p != first;
    if (p != last && *p == '.') {
        const char* fraction = digits(p + 1);
        any = any || fraction != p + 1;
        if (any) p = fraction;
    }
    if (!any) return {first, std::errc::invalid_argument};
    if (p != last && (*p == 'e' || *p == 'E')) {
        const char* q = p + 1;
        if (q != last && (*q == '+' || *q == '-')) ++q;
        const char* exponent = digits(q);
        if (exponent != q) p = exponent;
    }
    const std::string text(first, p);
    errno = 0;
    const double parsed = std::strtod(text.c_str(), nullptr);
    if (errno == ERANGE) return {p, std::errc::result_out_of_range};
    value = parsed;
    return {p, std::errc{}};
#endif
}

}  // namespace dyad::detail
