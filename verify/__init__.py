"""lieverify.verify: run float implementations against the reference and judge them."""
