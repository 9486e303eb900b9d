// PLACEHOLDER: replaced by its owner before landing.
