// Errors. Bad input (a model file that cannot be used) is a ModelError carrying where it
// was found; misuse of the API is std::invalid_argument / std::out_of_range with an exact
// message. Expected numeric failures (cannot assemble, singular, dead point) are not
// exceptions: they are returned as values (see dyad/core/status.hpp).
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace dyad {

/// Where an element of a model file stands (1-based line and column; 0 = unknown).
struct SourceLocation {
    std::string file;
    int line = 0;
    int column = 0;
};

/// Formats "file:line:column" (omitting what is unknown).
std::string toString(const SourceLocation& where);

/// Text of the file echoed in a message: quoted, and cut to at most 80 characters (UTF-8
/// code points) with its length when longer: 'abc', or 'abcd…' (100 000 characters).
std::string echoed(std::string_view text);

/// A slip that does not stop the model from loading (a bare angle of 60 rad, a `from`
/// turns away from the drawing, a link 10⁴× longer than its neighbour). toString reads
/// "FILE:LINE:COL: ELEMENT: MESSAGE", like a ModelError.
struct Warning {
    SourceLocation where;
    std::string element;
    std::string message;
};
std::string toString(const Warning& warning);

/// A model that cannot be used. what() reads
/// "FILE:LINE:COL: ELEMENT: PROBLEM" — e.g.
/// "four.yaml:12:5: joints.Q.links[1]: unknown link 'rocker2' (did you mean 'rocker'?)".
class ModelError : public std::runtime_error {
public:
    ModelError(SourceLocation where, std::string element, std::string problem);
    [[nodiscard]] const SourceLocation& where() const { return where_; }
    [[nodiscard]] const std::string& element() const { return element_; }
    [[nodiscard]] const std::string& problem() const { return problem_; }

private:
    SourceLocation where_;
    std::string element_;
    std::string problem_;
};

}  // namespace dyad
