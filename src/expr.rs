//! Expressions of x typed by a user (see issue: metro sample).
