// lexer.cpp: tokenizer for pbrt scene files (see lexer.h).
#include "meshio/lexer.h"

#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>

namespace mltedit {

namespace {

bool is_word_start(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
}

bool is_word_char(char c) {
    return is_word_start(c) || (c >= '0' && c <= '9');
}

bool is_number_start(char c) {
    return (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.';
}

bool is_number_char(char c) {
    return (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.' || c == 'e' || c == 'E';
}

} // namespace

std::string Token::describe() const {
    switch (kind) {
    case End:
        return "end of file";
    case String:
        return "string \"" + text + "\"";
    case Number:
        return "number " + text;
    case LeftBracket:
        return "'['";
    case RightBracket:
        return "']'";
    case Word:
        return "'" + text + "'";
    }
    return "token";
}

Lexer::Lexer(std::string text, std::string file) : text_(std::move(text)), file_(std::move(file)) {}

char Lexer::advance() {
    char c = text_[pos_++];
    if (c == '\n') {
        ++line_;
        column_ = 1;
    } else {
        ++column_;
    }
    return c;
}

void Lexer::skip_space_and_comments() {
    while (pos_ < text_.size()) {
        char c = text_[pos_];
        if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v') {
            advance();
        } else if (c == '#') {
            while (pos_ < text_.size() && text_[pos_] != '\n')
                advance();
        } else {
            return;
        }
    }
}

const Token& Lexer::peek() {
    if (!has_peeked_) {
        peeked_ = scan();
        has_peeked_ = true;
    }
    return peeked_;
}

Token Lexer::next() {
    if (has_peeked_) {
        has_peeked_ = false;
        return std::move(peeked_);
    }
    return scan();
}

Token Lexer::scan() {
    skip_space_and_comments();
    Token token;
    token.loc = here();
    if (pos_ >= text_.size()) return token; // End

    char c = text_[pos_];
    if (c == '[' || c == ']') {
        advance();
        token.kind = c == '[' ? Token::LeftBracket : Token::RightBracket;
        token.text = std::string(1, c);
        return token;
    }

    if (c == '"') {
        advance();
        token.kind = Token::String;
        while (true) {
            if (pos_ >= text_.size() || text_[pos_] == '\n')
                throw SceneError(token.loc, "unterminated string (missing closing '\"')");
            SourceLoc char_loc = here();
            char s = advance();
            if (s == '"') break;
            if (s == '\\') {
                if (pos_ >= text_.size())
                    throw SceneError(token.loc, "unterminated string (missing closing '\"')");
                char e = advance();
                switch (e) {
                case 'n':
                    s = '\n';
                    break;
                case 't':
                    s = '\t';
                    break;
                case '\\':
                case '"':
                case '\'':
                    s = e;
                    break;
                default:
                    throw SceneError(char_loc, std::string("unknown escape sequence '\\") + e +
                                                   "' in string");
                }
            }
            token.text += s;
        }
        return token;
    }

    if (is_number_start(c)) {
        token.kind = Token::Number;
        while (pos_ < text_.size() && is_number_char(text_[pos_]))
            token.text += advance();
        // A number glued to letters (e.g. "1.5x") is malformed, not two tokens.
        while (pos_ < text_.size() && is_word_char(text_[pos_]))
            token.text += advance();
        const char* begin = token.text.c_str();
        char* end = nullptr;
        errno = 0;
        double value = std::strtod(begin, &end);
        if (end != begin + token.text.size() || token.text.empty())
            throw SceneError(token.loc, "malformed number '" + token.text + "'");
        if (errno == ERANGE && std::fabs(value) > 1.0)
            throw SceneError(token.loc, "number '" + token.text +
                                            "' is out of range (not a finite 32-bit float)");
        if (!std::isfinite(value) || std::fabs(value) > FLT_MAX)
            throw SceneError(token.loc, "number '" + token.text +
                                            "' is out of range (not a finite 32-bit float)");
        token.number = value;
        return token;
    }

    if (is_word_start(c)) {
        token.kind = Token::Word;
        while (pos_ < text_.size() && is_word_char(text_[pos_]))
            token.text += advance();
        return token;
    }

    char shown[8];
    if (c >= 32 && c < 127)
        std::snprintf(shown, sizeof shown, "%c", c);
    else
        std::snprintf(shown, sizeof shown, "\\x%02x", unsigned((unsigned char)c));
    throw SceneError(token.loc, std::string("unexpected character '") + shown +
                                    "' (expected a directive, a quoted string, a number or '[')");
}

} // namespace mltedit
