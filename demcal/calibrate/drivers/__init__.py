"""The calibrations end to end: one target, several targets, two numbers, each in its
folder with its journal, lock, executor and progress (`session`)."""
