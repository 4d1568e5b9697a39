"""The participant-API benchmark's parts: the Node load generator and its bare baseline server
(``*.mjs``), and how each server under test is started, measured and verified."""
