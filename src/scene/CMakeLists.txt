# placeholder: owned by the scene work
