// lexer.h: splits pbrt scene text into tokens, each with its file, line and column.
//
// pbrt's grammar has five kinds of token: quoted strings, numbers, '[' and ']', and bare words
// (directive names, and true/false inside parameter values). '#' starts a comment that runs to
// the end of the line. The lexer owns no files: the parser opens one Lexer per file it reads
// (Include), so every token knows which file it came from.
#pragma once

#include "meshio/scene_desc.h"

#include <string>

namespace mltedit {

struct Token {
    enum Kind { End, String, Number, LeftBracket, RightBracket, Word } kind = End;
    std::string text;  // String: the unquoted, unescaped contents; Word/Number: as written
    double number = 0; // Number: the value (finite and within float range)
    SourceLoc loc;

    // For messages: `"text"`, `number 3.5`, `'['`, `end of file`...
    std::string describe() const;
};

class Lexer {
  public:
    // `file` names the source in every SourceLoc.
    Lexer(std::string text, std::string file);

    // The next token, consuming it. Throws SceneError on malformed input (unterminated string,
    // malformed number, stray character).
    Token next();
    // The next token without consuming it.
    const Token& peek();

    const std::string& file() const { return file_; }

  private:
    Token scan();
    void skip_space_and_comments();
    SourceLoc here() const { return SourceLoc{file_, line_, column_}; }
    char advance();

    std::string text_;
    std::string file_;
    size_t pos_ = 0;
    int line_ = 1, column_ = 1;
    bool has_peeked_ = false;
    Token peeked_;
};

} // namespace mltedit
