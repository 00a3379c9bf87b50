//! vengine
