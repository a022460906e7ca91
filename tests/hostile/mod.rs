//! Hostile input: a checked-in corpus of invalid scenarios (mutations of the shipped
//! specs, [`mutate`]) run through every subcommand with time and memory limits
//! ([`corpus`]).

mod corpus;
mod mutate;
