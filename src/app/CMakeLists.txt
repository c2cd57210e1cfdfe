# placeholder: owned by the app work
