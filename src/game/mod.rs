//! The coalition formation game (MODEL.md §2–§7).
