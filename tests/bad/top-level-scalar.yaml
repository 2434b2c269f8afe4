# tests/bad: the document is a scalar
just some words
