//! The io layer: everything that reads or writes files.
